//! What the property-based fuzzers of the text readers share (the runner is
//! [`super::runner`]): the edits of a text that do not depend on its format (bytes and lines deleted, inserted,
//! replaced, duplicated, swapped; the text cut).

use proptest::prelude::*;
use proptest::sample::Index;

/// An edit of a text that knows nothing of its format.
#[derive(Debug, Clone)]
pub enum Edit {
    DeleteBytes(Index, u8),
    InsertBytes(Index, String),
    ReplaceByte(Index, u8),
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    TruncateBytes(Index),
}

/// The edits, weighted as the fuzzers have them, inserting `token`s.
pub fn edit(token: impl Strategy<Value = String> + 'static) -> BoxedStrategy<Edit> {
    prop_oneof![
        2 => (any::<Index>(), 1u8..20).prop_map(|(i, n)| Edit::DeleteBytes(i, n)),
        3 => (any::<Index>(), token).prop_map(|(i, t)| Edit::InsertBytes(i, t)),
        1 => (any::<Index>(), any::<u8>()).prop_map(|(i, b)| Edit::ReplaceByte(i, b)),
        2 => any::<Index>().prop_map(Edit::DeleteLine),
        2 => any::<Index>().prop_map(Edit::DuplicateLine),
        2 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => any::<Index>().prop_map(Edit::TruncateBytes),
    ]
    .boxed()
}

/// `text` with `edit` applied; byte-level edits may break UTF-8, repaired lossily (the
/// readers take text).
pub fn apply(text: String, edit: &Edit) -> String {
    let bytes = |text: String, f: &dyn Fn(&mut Vec<u8>)| {
        let mut b = text.into_bytes();
        f(&mut b);
        String::from_utf8_lossy(&b).into_owned()
    };
    let lines = |text: String, f: &dyn Fn(&mut Vec<String>)| {
        let mut lines: Vec<String> = text.split('\n').map(str::to_string).collect();
        f(&mut lines);
        lines.join("\n")
    };
    match edit {
        Edit::DeleteBytes(i, k) => bytes(text, &|b| {
            if !b.is_empty() {
                let at = i.index(b.len());
                b.drain(at..(at + *k as usize).min(b.len()));
            }
        }),
        Edit::InsertBytes(i, t) => bytes(text, &|b| {
            let at = i.index(b.len() + 1);
            b.splice(at..at, t.bytes());
        }),
        Edit::ReplaceByte(i, x) => bytes(text, &|b| {
            if !b.is_empty() {
                let at = i.index(b.len());
                b[at] = *x;
            }
        }),
        Edit::DeleteLine(i) => lines(text, &|l| {
            l.remove(i.index(l.len()));
        }),
        Edit::DuplicateLine(i) => lines(text, &|l| {
            let at = i.index(l.len());
            let line = l[at].clone();
            l.insert(at, line);
        }),
        Edit::SwapLines(a, b) => lines(text, &|l| {
            let n = l.len();
            l.swap(a.index(n), b.index(n));
        }),
        Edit::TruncateBytes(i) => {
            let mut text = text;
            let mut at = i.index(text.len() + 1);
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.truncate(at);
            text
        }
    }
}
