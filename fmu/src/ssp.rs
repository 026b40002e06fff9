//! The example systems as SSP 1.0 archives: every `examples/<name>/` that holds a
//! `SystemStructure.ssd` becomes `<target>/ssp/<Name>.ssp` (`foot-pulled-by-calf` →
//! `FootPulledByCalf.ssp`), a zip of the `.ssd`, the folder's `resources/` files and,
//! for every component whose source is `resources/<X>.fmu`, the `X.fmu` the packager has
//! just written. A source naming an FMU the packager does not build is refused.

use quick_xml::events::Event;
use std::path::{Path, PathBuf};

/// The system description every example folder holds, and the archive's root entry.
const SSD: &str = "SystemStructure.ssd";
/// Where an SSP keeps its FMUs and parameter files, relative to the `.ssd`.
const RESOURCES: &str = "resources";

/// Writes `<out_dir>/<Name>.ssp` for every example system under `examples`, with the FMUs
/// `<fmu_dir>/<X>.fmu` for the model identifiers `built`; returns the archives written.
pub fn package_examples(
    examples: &Path,
    fmu_dir: &Path,
    out_dir: &Path,
    built: &[&str],
) -> Result<Vec<PathBuf>, String> {
    let mut written = Vec::new();
    for folder in example_folders(examples)? {
        let name = folder
            .file_name()
            .map(|n| archive_name(&n.to_string_lossy()))
            .unwrap_or_default();
        let entries = archive_entries(&folder, fmu_dir, built)?;
        std::fs::create_dir_all(out_dir)
            .map_err(|e| format!("cannot create {}: {e}", out_dir.display()))?;
        let out = out_dir.join(format!("{name}.ssp"));
        let borrowed: Vec<(String, &[u8], u32)> = entries
            .iter()
            .map(|(path, data)| (path.clone(), data.as_slice(), 0o644))
            .collect();
        super::write_zip(&out, &borrowed)?;
        written.push(out);
    }
    Ok(written)
}

/// `foot-pulled-by-calf` → `FootPulledByCalf`: the folder name in CamelCase, as the
/// FMUs are named by their model identifiers.
pub fn archive_name(folder: &str) -> String {
    folder
        .split(['-', '_', ' '])
        .filter(|part| !part.is_empty())
        .map(|part| {
            let mut chars = part.chars();
            chars
                .next()
                .map(|first| first.to_uppercase().chain(chars).collect::<String>())
                .unwrap_or_default()
        })
        .collect()
}

/// The subfolders of `examples` with a `SystemStructure.ssd`, sorted; none without `examples`.
fn example_folders(examples: &Path) -> Result<Vec<PathBuf>, String> {
    let Ok(listing) = std::fs::read_dir(examples) else {
        return Ok(Vec::new());
    };
    let mut folders: Vec<PathBuf> = listing
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.join(SSD).is_file())
        .collect();
    folders.sort();
    Ok(folders)
}

/// The archive's entries, in order: the `.ssd`, the folder's `resources/` files (sorted),
/// then each component's FMU once, in the order the `.ssd` names them.
fn archive_entries(
    folder: &Path,
    fmu_dir: &Path,
    built: &[&str],
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let ssd_path = folder.join(SSD);
    let ssd = read(&ssd_path)?;
    let text = String::from_utf8(ssd.clone())
        .map_err(|e| format!("{}: not UTF-8: {e}", ssd_path.display()))?;
    let mut entries = vec![(SSD.to_string(), ssd)];
    let mut files = Vec::new();
    list_files(&folder.join(RESOURCES), RESOURCES, &mut files)?;
    files.sort();
    for (entry, path) in files {
        entries.push((entry, read(&path)?));
    }
    for (component, source) in
        component_sources(&text).map_err(|e| format!("{}: {e}", ssd_path.display()))?
    {
        let identifier = source
            .strip_prefix("resources/")
            .and_then(|file| file.strip_suffix(".fmu"))
            .filter(|id| built.contains(id))
            .map(str::to_string)
            .ok_or_else(|| {
                format!(
                    "{}: component `{component}` has source=\"{source}\", which is not an FMU \
                     the packager builds (resources/<X>.fmu with X one of {})",
                    ssd_path.display(),
                    built.join(", ")
                )
            })?;
        if entries.iter().any(|(entry, _)| *entry == source) {
            if folder.join(&source).is_file() {
                return Err(format!(
                    "{}: {source} is both in the example folder and built by the packager; \
                     remove the folder's copy",
                    ssd_path.display()
                ));
            }
            continue; // a second component of the same FMU
        }
        entries.push((source, read(&fmu_dir.join(format!("{identifier}.fmu")))?));
    }
    Ok(entries)
}

/// Every component of the system description (nested systems included) as (name, source).
fn component_sources(ssd: &str) -> Result<Vec<(String, String)>, String> {
    let mut reader = quick_xml::Reader::from_str(ssd);
    let mut components = Vec::new();
    loop {
        match reader.read_event() {
            Err(e) => return Err(format!("malformed XML: {e}")),
            Ok(Event::Eof) => return Ok(components),
            Ok(Event::Start(e) | Event::Empty(e)) if e.local_name().as_ref() == b"Component" => {
                let (mut name, mut source) = (String::new(), None);
                for attr in e.attributes() {
                    let attr = attr.map_err(|e| format!("malformed attribute: {e}"))?;
                    let value = attr
                        .unescape_value()
                        .map_err(|e| format!("malformed attribute: {e}"))?
                        .into_owned();
                    match attr.key.as_ref() {
                        b"name" => name = value,
                        b"source" => source = Some(value),
                        _ => {}
                    }
                }
                let source =
                    source.ok_or_else(|| format!("component `{name}` has no source attribute"))?;
                components.push((name, source));
            }
            Ok(_) => {}
        }
    }
}

/// The files under `dir` (recursively) as (archive entry under `prefix`, path on disk).
fn list_files(dir: &Path, prefix: &str, out: &mut Vec<(String, PathBuf)>) -> Result<(), String> {
    let Ok(listing) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in listing {
        let entry = entry.map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
        let path = entry.path();
        let name = format!("{prefix}/{}", entry.file_name().to_string_lossy());
        if path.is_dir() {
            list_files(&path, &name, out)?;
        } else {
            out.push((name, path));
        }
    }
    Ok(())
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    #[test]
    fn folder_names_become_camel_case_archive_names() {
        assert_eq!(archive_name("foot-pulled-by-calf"), "FootPulledByCalf");
        assert_eq!(archive_name("balance_on-ankles"), "BalanceOnAnkles");
        assert_eq!(archive_name("Already"), "Already");
        assert_eq!(archive_name("a--b"), "AB");
    }

    const SYSTEM: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="T"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="T">
    <ssd:Elements>
      <ssd:Component name="foot" source="resources/AnkleSegment.fmu"/>
      <ssd:Component name="calf" source="resources/Achilles.fmu">
        <ssd:Connectors><ssd:Connector name="ankle.angle" kind="input"/></ssd:Connectors>
      </ssd:Component>
      <ssd:System name="inner"><ssd:Elements>
        <ssd:Component name="calf2" source="resources/Achilles.fmu"/>
      </ssd:Elements></ssd:System>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;

    /// A scratch folder with `examples/two-fmus/` (the system above and a parameter file)
    /// and `fmu/` holding stand-ins for the two built FMUs.
    fn scratch(system: &str) -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let root = std::env::temp_dir().join(format!(
            "fmu-ssp-test-{}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        let example = root.join("examples/two-fmus");
        std::fs::create_dir_all(example.join("resources")).unwrap();
        std::fs::create_dir_all(root.join("examples/no-system")).unwrap();
        std::fs::create_dir_all(root.join("fmu")).unwrap();
        std::fs::write(example.join(SSD), system).unwrap();
        std::fs::write(example.join("resources/parameters.ssv"), "<ssv/>").unwrap();
        std::fs::write(root.join("fmu/Achilles.fmu"), "achilles bytes").unwrap();
        std::fs::write(root.join("fmu/AnkleSegment.fmu"), "segment bytes").unwrap();
        root
    }

    #[test]
    fn the_archive_holds_the_system_its_resources_and_the_built_fmus() {
        let root = scratch(SYSTEM);
        let written = package_examples(
            &root.join("examples"),
            &root.join("fmu"),
            &root.join("ssp"),
            &["Achilles", "AnkleSegment"],
        )
        .unwrap();
        // the folder without a SystemStructure.ssd is no system
        assert_eq!(written, vec![root.join("ssp/TwoFmus.ssp")]);
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&written[0]).unwrap()).unwrap();
        let names: Vec<String> = zip.file_names().map(String::from).collect();
        assert_eq!(
            names,
            [
                SSD,
                "resources/parameters.ssv",
                "resources/AnkleSegment.fmu",
                "resources/Achilles.fmu"
            ]
        );
        let mut content = |name: &str| {
            let mut text = String::new();
            zip.by_name(name)
                .unwrap()
                .read_to_string(&mut text)
                .unwrap();
            text
        };
        assert_eq!(content(SSD), SYSTEM);
        assert_eq!(content("resources/Achilles.fmu"), "achilles bytes");
        assert_eq!(content("resources/AnkleSegment.fmu"), "segment bytes");
        // The FMUs, zips already, are stored (an importer reads them without inflating);
        // the text files deflated.
        for (name, method) in [
            (SSD, zip::CompressionMethod::Deflated),
            ("resources/parameters.ssv", zip::CompressionMethod::Deflated),
            ("resources/Achilles.fmu", zip::CompressionMethod::Stored),
            ("resources/AnkleSegment.fmu", zip::CompressionMethod::Stored),
        ] {
            assert_eq!(zip.by_name(name).unwrap().compression(), method, "{name}");
        }
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn a_source_the_packager_does_not_build_is_refused_naming_the_ssd_and_the_component() {
        let root = scratch(&SYSTEM.replace("resources/AnkleSegment.fmu", "resources/Other.fmu"));
        let error = package_examples(
            &root.join("examples"),
            &root.join("fmu"),
            &root.join("ssp"),
            &["Achilles", "AnkleSegment"],
        )
        .unwrap_err();
        assert!(error.contains("two-fmus/SystemStructure.ssd"), "{error}");
        assert!(error.contains("component `foot`"), "{error}");
        assert!(error.contains("resources/Other.fmu"), "{error}");
        assert!(!root.join("ssp/TwoFmus.ssp").exists());
        std::fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn the_repository_examples_name_only_fmus_the_packager_builds() {
        let examples = crate::workspace_root().join("examples");
        let built: Vec<&str> = crate::PACKAGES.iter().map(|p| p.model_identifier).collect();
        for folder in example_folders(&examples).unwrap() {
            let ssd = std::fs::read_to_string(folder.join(SSD)).unwrap();
            let components = component_sources(&ssd).unwrap();
            assert!(!components.is_empty(), "{}", folder.display());
            for (component, source) in components {
                let id = source
                    .strip_prefix("resources/")
                    .and_then(|s| s.strip_suffix(".fmu"));
                assert!(
                    id.is_some_and(|id| built.contains(&id)),
                    "{}: {component} {source}",
                    folder.display()
                );
            }
        }
    }
}
