//! What commands print, as serialisable records whose keys carry their units. The records are
//! the libraries' (`uwllf_model::record`, `uwllf_scenario::provenance`), shared with the Python
//! module; this module names them where the commands look for them.

pub use uwllf_model::record::{DetectionRecord, EvaluationCsvRow, EvaluationRecord, LevelRecord};
pub use uwllf_scenario::provenance::{Provenance, WithProvenance};
