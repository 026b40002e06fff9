//! Names for people: "did you mean …" for a misspelt one, and readable labels for the
//! raw names of columns and variables.

/// Up to five of `names` closest to `name` (edit distance ignoring case, or one
/// containing the other), closest first.
pub fn close_names<'a>(name: &str, names: impl Iterator<Item = &'a str>) -> Vec<String> {
    let wanted = name.to_lowercase();
    let limit = (wanted.chars().count() / 3).max(2);
    let mut scored: Vec<(usize, &str)> = names
        .filter_map(|candidate| {
            let lower = candidate.to_lowercase();
            let distance = edit_distance(&wanted, &lower);
            let related = wanted.len() >= 3
                && lower.len() >= 3
                && (lower.contains(&wanted) || wanted.contains(&lower));
            (distance <= limit || related).then_some((distance, candidate))
        })
        .collect();
    scored.sort();
    scored.dedup();
    scored
        .into_iter()
        .take(5)
        .map(|(_, n)| n.to_owned())
        .collect()
}

/// Whether `name` looks like `wanted` misspelt: the same ignoring case, or one edit
/// apart (two when `wanted` has 10 characters or more), as `grf.X` or `grf_x` for `grf.x`.
pub fn resembles(name: &str, wanted: &str) -> bool {
    let limit = if wanted.chars().count() >= 10 { 2 } else { 1 };
    edit_distance(&name.to_lowercase(), &wanted.to_lowercase()) <= limit
}

/// Levenshtein distance in characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

/// The units that end column names (`…_Nm`), as a label shows them.
const UNITS: [(&str, &str); 9] = [
    ("Nm", "N·m"),
    ("N", "N"),
    ("m", "m"),
    ("mm", "mm"),
    ("rad", "rad"),
    ("deg", "°"),
    ("s", "s"),
    ("kg", "kg"),
    ("pct", "%"),
];

/// Words of names that are their sources rather than the quantity (`…_opensimID_…`).
const SOURCES: [(&str, &str); 5] = [
    ("opensimid", "OpenSim ID"),
    ("opensim", "OpenSim"),
    ("pycgm2", "pyCGM2"),
    ("fmu", "FMU"),
    ("lab", "lab"),
];

/// Words written in capitals.
const ACRONYMS: [(&str, &str); 6] = [
    ("grf", "GRF"),
    ("cop", "CoP"),
    ("mtu", "MTU"),
    ("emg", "EMG"),
    ("id", "ID"),
    ("bw", "BW"),
];

/// `activeForce` → `active force`.
fn split_camel(word: &str) -> String {
    let mut out = String::new();
    let chars: Vec<char> = word.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        let next_lower = chars.get(i + 1).is_some_and(|n| n.is_lowercase());
        let prev_lower = i > 0 && chars[i - 1].is_lowercase();
        if i > 0 && c.is_uppercase() && (prev_lower || next_lower) {
            out.push(' ');
        }
        out.extend(c.to_lowercase());
    }
    out
}

/// A column or variable name as a plot's legend shows it: `ankle.moment` → "ankle
/// moment", `grf.x` → "GRF x", OpenSim's `ankle_angle_r_moment_opensimID_Nm` → "right
/// ankle moment (OpenSim ID, N·m)". The side (`r`, `l`) leads; the sources and a
/// trailing unit go in brackets; OpenSim's `<coordinate>_angle_<side>_moment` is the
/// moment about the joint, so its `angle` goes.
pub fn readable(name: &str) -> String {
    let mut tokens: Vec<&str> = name
        .split(['_', '.', ' '])
        .filter(|t| !t.is_empty())
        .collect();
    let mut unit = None;
    if tokens.len() > 1 {
        if let Some(&(_, shown)) = UNITS.iter().find(|(u, _)| Some(u) == tokens.last()) {
            unit = Some(shown);
            tokens.pop();
        }
    }
    let mut side = None;
    let mut sources = Vec::new();
    let mut words: Vec<String> = Vec::new();
    for (i, token) in tokens.iter().enumerate() {
        let lower = token.to_lowercase();
        if side.is_none() && matches!(lower.as_str(), "r" | "l") {
            side = Some(if lower == "r" { "right" } else { "left" });
        } else if let Some(&(_, shown)) = SOURCES.iter().find(|(s, _)| *s == lower) {
            sources.push(shown);
        } else if let Some(&(_, shown)) = ACRONYMS.iter().find(|(a, _)| *a == lower) {
            words.push(shown.to_owned());
        } else if lower == "angle"
            && tokens[i + 1..]
                .iter()
                .find(|t| !matches!(t.to_lowercase().as_str(), "r" | "l"))
                .is_some_and(|t| matches!(t.to_lowercase().as_str(), "moment" | "force"))
        {
            // OpenSim's generalized force about the coordinate `ankle_angle_r`
        } else {
            words.push(split_camel(token));
        }
    }
    let mut label = side
        .into_iter()
        .map(str::to_owned)
        .chain(words)
        .collect::<Vec<_>>()
        .join(" ");
    let brackets: Vec<&str> = sources.into_iter().chain(unit).collect();
    if !brackets.is_empty() {
        label = format!("{label} ({})", brackets.join(", "));
    }
    if label.is_empty() {
        name.to_owned()
    } else {
        label
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_close_names() {
        let names = ["grf.x", "grf.y", "cop.x", "foot.angle"];
        assert_eq!(close_names("grf.z", names.into_iter()), ["grf.x", "grf.y"]);
        assert_eq!(close_names("angle", names.into_iter()), ["foot.angle"]);
        assert!(close_names("tendon.forceIn", names.into_iter()).is_empty());
    }

    #[test]
    fn misspellings_resemble_the_name() {
        assert!(resembles("grf.X", "grf.x") && resembles("grf_x", "grf.x"));
        assert!(resembles("foot.com_a", "foot.com.ax"));
        assert!(!resembles("ankle_angle_r", "ankle.angle") && !resembles("cop.x", "grf.x"));
    }

    #[test]
    fn readable_labels() {
        let cases = [
            (
                "ankle_angle_r_moment_opensimID_Nm",
                "right ankle moment (OpenSim ID, N·m)",
            ),
            ("ankle.moment", "ankle moment"),
            ("tendon.force", "tendon force"),
            ("grf.x", "GRF x"),
            ("cop_l_x_mm", "left CoP x (mm)"),
            ("muscle.activeForce", "muscle active force"),
            ("knee_angle_l", "left knee angle"),
            ("hip_flexion_r_moment", "right hip flexion moment"),
            ("time", "time"),
            ("m", "m"),
            ("mtu.lengthChange", "MTU length change"),
        ];
        for (name, label) in cases {
            assert_eq!(readable(name), label, "{name}");
        }
    }
}
