//! The checkpoint of a sweep: every finished state appended as one JSON line with the
//! identity it was computed under, flushed at once, so an interrupted sweep resumes from
//! what it wrote (a line cut short by a kill is skipped when read back, and a state is
//! reused only under the same identity).

use super::identity::Identity;
use super::record::StateRecord;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Mutex;

/// The key of a state in a sweep: its (ρ, u) to the bit and the fingerprint of the rest of
/// what determines it (every other key's value, the grid, the solver, the code).
pub type Key = (u64, u64, String);

pub fn key(rho: f64, u: f64, fingerprint: &str) -> Key {
    (rho.to_bits(), u.to_bits(), fingerprint.to_string())
}

/// One line of a checkpoint.
#[derive(Serialize, Deserialize)]
struct Line<'a> {
    identity: std::borrow::Cow<'a, Identity>,
    record: std::borrow::Cow<'a, StateRecord>,
}

fn line(identity: &Identity, rec: &StateRecord) -> Option<String> {
    serde_json::to_string(&Line {
        identity: std::borrow::Cow::Borrowed(identity),
        record: std::borrow::Cow::Borrowed(rec),
    })
    .ok()
}

/// Append one finished state.
pub fn append(file: &Mutex<std::fs::File>, identity: &Identity, rec: &StateRecord) {
    if let Some(l) = line(identity, rec) {
        let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
        let _ = writeln!(f, "{l}");
        let _ = f.flush();
    }
}

/// The states a checkpoint file holds, each with its identity (the last line of a key
/// wins; lines that do not parse, such as a partly written last one, are skipped).
pub fn read(path: &Path) -> HashMap<Key, (Identity, StateRecord)> {
    let mut map = HashMap::new();
    if let Ok(f) = std::fs::File::open(path) {
        for text in std::io::BufReader::new(f).lines().map_while(Result::ok) {
            if let Ok(l) = serde_json::from_str::<Line>(&text) {
                let (id, r) = (l.identity.into_owned(), l.record.into_owned());
                map.insert(key(r.rho, r.u, &id.fingerprint()), (id, r));
            }
        }
    }
    map
}

/// The records, each with its identity, as checkpoint lines.
pub fn lines(records: &[(Identity, StateRecord)]) -> String {
    let mut out = String::new();
    for l in records.iter().filter_map(|(id, r)| line(id, r)) {
        out.push_str(&l);
        out.push('\n');
    }
    out
}
