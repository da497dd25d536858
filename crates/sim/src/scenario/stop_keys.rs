//! The joints' end stops' keys of a `[plant]` table ([`StopKeys`]), read by each family's loader;
//! the stops in the integrated system are [`crate::stops`].
use aeroarm_core::stops::JointStops;

/// The stops' keys of a `[plant]` table (`joint_stops`, `stop_stiffness`, `stop_damping`,
/// `stroke_<joint>` per joint), read by each family's loader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopKeys<const J: usize> {
    /// `joint_stops`: the strokes' ends are stops (default false: no stops).
    pub joint_stops: bool,
    /// `stop_stiffness` k [N/m] (default 1e4).
    pub stop_stiffness: f64,
    /// `stop_damping` b [N s/m] (default 50).
    pub stop_damping: f64,
    /// `stroke_<joint>` `[lo, hi]` \[m\] per joint (unset: no stops on that joint).
    pub stroke: [Option<[f64; 2]>; J],
}

impl<const J: usize> Default for StopKeys<J> {
    fn default() -> Self {
        Self { joint_stops: false, stop_stiffness: 1e4, stop_damping: 50.0, stroke: [None; J] }
    }
}

impl<const J: usize> StopKeys<J> {
    /// Whether `key` is one of these keys for joints named `joints`.
    pub fn has(key: &str, joints: &[&str; J]) -> bool {
        matches!(key, "joint_stops" | "stop_stiffness" | "stop_damping")
            || key.strip_prefix("stroke_").is_some_and(|j| joints.contains(&j))
    }

    /// Read `key`'s value (one of [`StopKeys::has`]).
    pub fn read<'de, A: serde::de::MapAccess<'de>>(
        &mut self,
        key: &str,
        map: &mut A,
        joints: &[&str; J],
    ) -> Result<(), A::Error> {
        match key {
            "joint_stops" => self.joint_stops = map.next_value()?,
            "stop_stiffness" => self.stop_stiffness = map.next_value()?,
            "stop_damping" => self.stop_damping = map.next_value()?,
            _ => {
                let j = joints.iter().position(|n| Some(*n) == key.strip_prefix("stroke_")).expect("a stroke key");
                self.stroke[j] = Some(map.next_value()?);
            }
        }
        Ok(())
    }

    /// Every problem of the keys (`prefix` is the table, e.g. `plant`).
    pub(crate) fn validate(&self, v: &mut super::validate::Validator, prefix: &str, joints: &[&str; J]) {
        for (j, r) in self.stroke.iter().enumerate() {
            if let Some(r) = r {
                let key = format!("{prefix}.stroke_{}", joints[j]);
                v.range(&key, *r);
                if r[0] == r[1] {
                    v.fail(&key, format!("[{}, {}]", r[0], r[1]), "a stroke [lo, hi] with lo < hi [m]");
                }
            }
        }
        if !self.joint_stops {
            return;
        }
        v.positive(&format!("{prefix}.stop_stiffness"), self.stop_stiffness);
        v.non_negative(&format!("{prefix}.stop_damping"), self.stop_damping);
        if self.stroke.iter().all(Option::is_none) {
            let keys: Vec<String> = joints.iter().map(|j| format!("stroke_{j}")).collect();
            v.fail(
                &format!("{prefix}.joint_stops"),
                true,
                &format!("a stroke to stop at: set at least one of {} = [lo, hi] [m]", keys.join(", ")),
            );
        }
    }

    /// The stops these keys configure (`None` unless `joint_stops`).
    pub fn stops(&self) -> Option<JointStops<J>> {
        self.joint_stops.then(|| JointStops::kelvin_voigt(self.stroke, self.stop_stiffness, self.stop_damping))
    }
}
