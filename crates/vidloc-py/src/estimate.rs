//! One frame's estimate as the bindings return it: frame index, timestamp, the pose's parts, and
//! the uncertainty as the JSON object of the frame's record in `frames.jsonl` (the same
//! [`UncertaintyRecord`] `vidloc predict` writes, so the Python dict has the same keys).

use vidloc_forest::RansacPose;
use vidloc_nn::inference::Estimate;
use vidloc_predict::UncertaintyRecord;

use crate::pose::PoseParts;

/// A pose estimate of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateData {
    /// Index of the frame in its stream, from 0.
    pub frame: usize,
    /// Seconds.
    pub timestamp: f64,
    pub pose: PoseParts,
    /// The uncertainty record as a JSON object (`{"kind": "none"}`, `{"kind": "mixture", …}`).
    pub uncertainty_json: String,
}

impl EstimateData {
    /// A relocalizer's estimate.
    pub fn of(e: &Estimate) -> EstimateData {
        EstimateData {
            frame: e.frame,
            timestamp: e.timestamp,
            pose: PoseParts::of(&e.pose),
            uncertainty_json: json(&UncertaintyRecord::of(&e.uncertainty)),
        }
    }

    /// A SCoRe Forest's pose of frame `frame` (its inliers as the uncertainty).
    pub fn of_forest(frame: usize, timestamp: f64, p: &RansacPose) -> EstimateData {
        EstimateData {
            frame,
            timestamp,
            pose: PoseParts::of(&p.pose),
            uncertainty_json: json(&UncertaintyRecord::Forest {
                inliers: p.inliers,
                observations: p.observations,
            }),
        }
    }
}

fn json(record: &UncertaintyRecord) -> String {
    // A record of numbers and strings always serialises.
    serde_json::to_string(record).unwrap_or_else(|e| format!("{{\"kind\":\"error\",\"reason\":\"{e}\"}}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vidloc_geometry::{CamToWorld, Pose};
    use vidloc_nn::inference::Uncertainty;

    #[test]
    fn the_uncertainty_is_the_records_json() {
        let e = Estimate {
            frame: 3,
            timestamp: 0.1,
            pose: CamToWorld(Pose::IDENTITY),
            uncertainty: Uncertainty::None,
        };
        let d = EstimateData::of(&e);
        assert_eq!((d.frame, d.timestamp), (3, 0.1));
        assert_eq!(d.uncertainty_json, r#"{"kind":"none"}"#);
        let f = RansacPose {
            pose: CamToWorld(Pose::IDENTITY),
            inliers: 7,
            observations: 9,
        };
        assert_eq!(
            EstimateData::of_forest(1, 2.0, &f).uncertainty_json,
            r#"{"kind":"forest","inliers":7,"observations":9}"#
        );
    }
}
