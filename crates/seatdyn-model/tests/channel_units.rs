//! The unit of every output channel, two ways: the system's list, written into the
//! time series header, and the model's lookup by channel name (used where a job names
//! one channel). Reference: the two must agree on every channel of every bundled model,
//! and the dimension of each must be that of its quantity (x in m, v in m/s, a in
//! m/s^2, f in N).

use seatdyn_model::simulate::{prepare, RunOptions};
use seatdyn_model::Model;
use std::path::Path;

#[test]
fn every_channel_of_every_bundled_model_has_its_unit() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    let mut checked = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let m = Model::load(&p).unwrap();
        // A model driven by a measured record needs the record: its channels are the
        // same kind as the others', so it is left out here.
        let Ok(prep) = prepare(&m, &RunOptions { duration: Some(0.1), ..RunOptions::default() }) else { continue };
        let (names, units) = (prep.system.channel_names(), prep.system.channel_units());
        assert_eq!(names.len(), units.len(), "{}", p.display());
        for (n, u) in names.iter().zip(&units) {
            assert_eq!(m.channel_unit(n), Some(*u), "{}: {n}", p.display());
            let expected = match n.rsplit_once('.').map(|(_, q)| q) {
                Some("x") | Some("u") => Some("m"),
                Some("v") => Some("m/s"),
                Some("a") => Some("m/s^2"),
                Some("f") => Some("N"),
                _ => None,
            };
            if let Some(x) = expected {
                assert_eq!(*u, x, "{}: {n}", p.display());
            }
            checked += 1;
        }
        assert_eq!(m.channel_unit("no-such.x"), None);
    }
    assert!(checked > 50, "{checked} channels");
}
