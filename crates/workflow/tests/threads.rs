//! The Monte Carlo of a configuration does not depend on the thread count (its random streams
//! are keyed by seed, run and path): what lets `uwllf.distributed` give a task any
//! share of a worker's cores and still equal the single-process run bit for bit.

use std::path::Path;

use uwllf_workflow::suite::{self, SuiteOptions};

#[test]
fn a_configuration_is_the_same_on_one_and_on_two_threads() {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/validation");
    let o = SuiteOptions {
        samples: 2000,
        ranges_al: Some(vec![1.0, 3.0]),
        only: vec!["hg-0.8".into()],
        ..SuiteOptions::new(shipped)
    };
    let c = &suite::configurations(&o).unwrap()[0];
    let p = suite::prepare(c, &o).unwrap();
    let on = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let run = pool.install(|| p.run(&o, &|_, _| {})).unwrap();
        (serde_json::to_string(&run.rows).unwrap(), serde_json::to_string(&run.detection).unwrap())
    };
    assert_eq!(on(1), on(2));
}
