//! The checkpoint of a sweep: every finished state appended as one JSON line, flushed at
//! once, so an interrupted sweep resumes from what it wrote (a line cut short by a kill is
//! skipped when read back).

use super::record::StateRecord;
use std::collections::HashMap;
use std::io::{BufRead, Write};
use std::path::Path;
use std::sync::Mutex;

/// The key of a state in a sweep: its (ρ, u) to the bit.
pub type Key = (u64, u64);

pub fn key(rho: f64, u: f64) -> Key {
    (rho.to_bits(), u.to_bits())
}

/// Append one finished state.
pub fn append(file: &Mutex<std::fs::File>, rec: &StateRecord) {
    if let Ok(line) = serde_json::to_string(rec) {
        let mut f = file.lock().unwrap_or_else(|e| e.into_inner());
        let _ = writeln!(f, "{line}");
        let _ = f.flush();
    }
}

/// Read a checkpoint file (ignoring lines that do not parse, such as a partly written last
/// one).
pub fn read(path: &Path) -> HashMap<Key, StateRecord> {
    let mut map = HashMap::new();
    if let Ok(f) = std::fs::File::open(path) {
        for line in std::io::BufReader::new(f).lines().map_while(Result::ok) {
            if let Ok(r) = serde_json::from_str::<StateRecord>(&line) {
                map.insert(key(r.rho, r.u), r);
            }
        }
    }
    map
}

/// The records as checkpoint lines.
pub fn lines(records: &[StateRecord]) -> String {
    let mut out = String::new();
    for r in records {
        if let Ok(l) = serde_json::to_string(r) {
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}
