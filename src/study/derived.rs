//! Quantities derived from the sweeps of a study: at each (ρ, u) a linear combination of the
//! sweeps' energies (such as ΔE = E_tube − E_1p), from the extrapolated energies where the
//! sweeps have error estimates, with the error bars combined.

use super::checkpoint::{Key, key};
use super::record::StateRecord;
use crate::config::{Derived, Units};
use crate::output::{Csv, num};
use std::collections::HashMap;

/// One row of a derived quantity.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DerivedRow {
    pub rho: f64,
    pub u: f64,
    /// The value, where every term's state is a physical solution.
    pub value: Option<f64>,
    /// Σ|c|·bar of the terms, where every term has an error estimate: the GCI bars are
    /// bounds, so they add linearly.
    pub error_bar: Option<f64>,
    /// Each term's energy and error bar.
    pub terms: Vec<(Option<f64>, Option<f64>)>,
}

/// The best energy of a state and its bar: extrapolated where estimated.
fn best(r: &StateRecord) -> (Option<f64>, Option<f64>) {
    let e = r.energy();
    match (&r.error, e) {
        (Some(est), Some(_)) => (Some(est.extrapolated), Some(est.error_bar)),
        _ => (e, None),
    }
}

/// The rows of `d` at every (ρ, u) of its first term's sweep; `records` gives a sweep's
/// records by name.
pub fn evaluate<'a>(d: &Derived, records: impl Fn(&str) -> &'a [StateRecord]) -> Vec<DerivedRow> {
    let by_key: HashMap<&str, HashMap<Key, &StateRecord>> = d
        .terms
        .iter()
        .map(|t| {
            let recs = records(&t.sweep);
            (
                t.sweep.as_str(),
                recs.iter().map(|r| (key(r.rho, r.u), r)).collect(),
            )
        })
        .collect();
    let first = records(&d.terms[0].sweep);
    first
        .iter()
        .map(|r0| {
            let k = key(r0.rho, r0.u);
            let terms: Vec<(Option<f64>, Option<f64>)> = d
                .terms
                .iter()
                .map(|t| {
                    by_key[t.sweep.as_str()]
                        .get(&k)
                        .map_or((None, None), |r| best(r))
                })
                .collect();
            let value = d
                .terms
                .iter()
                .zip(&terms)
                .map(|(t, e)| e.0.map(|e| t.coef * e))
                .sum();
            let error_bar = d
                .terms
                .iter()
                .zip(&terms)
                .map(|(t, e)| e.1.map(|b| t.coef.abs() * b))
                .sum();
            DerivedRow {
                rho: r0.rho,
                u: r0.u,
                value,
                error_bar,
                terms,
            }
        })
        .collect()
}

/// The table of a derived quantity: ρ, u, its value and bar (and in k_BT with units), and
/// every term's energy and bar.
pub fn table(d: &Derived, rows: &[DerivedRow], units: Option<&Units>) -> Csv {
    let mut head = vec![
        "rho".to_string(),
        "u".into(),
        d.name.clone(),
        format!("{}_error_bar", d.name),
    ];
    if units.is_some() {
        head.extend([format!("{}_kT", d.name), format!("{}_error_bar_kT", d.name)]);
    }
    for t in &d.terms {
        head.extend([format!("E_{}", t.sweep), format!("E_{}_error_bar", t.sweep)]);
    }
    let mut csv = Csv::new(&head.iter().map(String::as_str).collect::<Vec<_>>());
    for r in rows {
        let mut row = vec![
            r.rho.to_string(),
            r.u.to_string(),
            num(r.value),
            num(r.error_bar),
        ];
        if let Some(u) = units {
            let kt = |v: Option<f64>| num(v.map(|v| u.energy_kt(v)));
            row.extend([kt(r.value), kt(r.error_bar)]);
        }
        for &(e, b) in &r.terms {
            row.extend([num(e), num(b)]);
        }
        csv.row(&row);
    }
    csv
}
