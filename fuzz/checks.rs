//! What every fuzz target checks, shared by the libFuzzer targets in
//! `fuzz_targets/` and by the replay of the committed corpus in `cargo test`
//! (`tests/integration/fuzz_corpus.rs`). Any input may be refused; none may
//! panic, and an accepted one must keep the loader's promises. Each check
//! returns whether the input was accepted.

use std::path::Path;

use slipsearch::analysis::identify;
use slipsearch::params::Params;
use slipsearch::table::GainTable;

/// A gain table's CSV: refused, or loaded and answering every look-up
/// (inside, on the edges and outside the grid) with finite numbers or an
/// error.
pub fn table_loader(data: &[u8]) -> bool {
    let Ok(table) = GainTable::from_csv_reader(data) else {
        return false;
    };
    let probes = |axis: &[f64]| {
        let (lo, hi) = (axis[0], axis[axis.len() - 1]);
        [lo, hi, 0.5 * (lo + hi), lo - 1.0, hi + 1.0, f64::NAN]
    };
    for h in probes(table.heights()) {
        for v in probes(table.vels()) {
            if let Ok(l) = table.lookup(h, v) {
                assert!(
                    [l.u_star, l.k, l.a, l.b, l.h, l.v]
                        .iter()
                        .all(|x| x.is_finite()),
                    "look-up ({h}, {v}) of a loaded table gave {l:?}"
                );
            }
        }
    }
    true
}

/// A parameter file: refused, or valid and written back by `to_toml` to a
/// text that reads back to the same parameters.
pub fn param_file(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    let path = Path::new("fuzz.toml");
    let Ok(params) = Params::from_toml_str(text, path) else {
        return false;
    };
    assert!(params.validate().is_ok(), "an accepted file is valid");
    let back = Params::from_toml_str(&params.to_toml(), path)
        .unwrap_or_else(|e| panic!("to_toml of an accepted file does not read back: {e}"));
    assert_eq!(back, params, "to_toml round trip");
    true
}

/// A step log for `identify`: refused, or parsed into finite steps whose fit
/// is refused or finite.
pub fn step_log(data: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(data) else {
        return false;
    };
    let Ok(steps) = identify::parse_csv(text, None) else {
        return false;
    };
    let Ok(fit) = identify::fit(&steps) else {
        return false;
    };
    let numbers = [fit.a, fit.b, fit.c, fit.sigma, fit.delta_max, fit.rss];
    assert!(
        numbers.iter().all(|x| x.is_finite()) && fit.se.iter().all(|x| x.is_finite()),
        "an accepted fit is finite: {numbers:?}, se {:?}",
        fit.se
    );
    true
}
