//! Marking strategies of the incremental mode (`--marks NAME`): how the pixels a dynamic object
//! can change are found, from the proven exact method to cheaper approximations
//! (docs/INCREMENTAL.md, "Marking strategies"). Only `exact` is exact; the others are used only
//! when asked for, and the run says that its frames may differ from stock's.

use serde::{Deserialize, Serialize};

/// A marking strategy.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Marks {
    /// Dark and bright probes of the scene with boxes for the dynamic objects, tracing every
    /// sample the final render may trace (threshold 0 where the user antialiases): provably
    /// exact.
    #[default]
    Exact,
    /// The same probes with one sample per pixel (its centre): exact except where
    /// antialiasing sub-samples reach a dynamic object's box while no pixel centre's rays do.
    Centre,
    /// What the camera sees of the boxes directly: the dark and bright probes of the boxes
    /// alone (every other object and light left out), one sample per pixel. Misses shadows,
    /// reflections and refractions of the dynamic objects.
    Silhouette,
    /// The screen rectangles of each frame's boxes projected by the camera model
    /// (`scene::camera`), no probe at all; where the camera is not modelled, `silhouette`.
    /// Misses what `silhouette` misses.
    Boxes,
}

impl Marks {
    pub const ALL: [Marks; 4] = [Marks::Exact, Marks::Centre, Marks::Silhouette, Marks::Boxes];

    /// The name `--marks` takes, the report and the progress output show.
    pub fn name(self) -> &'static str {
        match self {
            Marks::Exact => "exact",
            Marks::Centre => "centre",
            Marks::Silhouette => "silhouette",
            Marks::Boxes => "boxes",
        }
    }

    pub fn from_name(name: &str) -> Option<Marks> {
        Marks::ALL.into_iter().find(|m| m.name() == name)
    }

    pub fn is_exact(self) -> bool {
        self == Marks::Exact
    }

    /// What an approximate strategy may miss (None: nothing).
    pub fn misses(self) -> Option<&'static str> {
        match self {
            Marks::Exact => None,
            Marks::Centre => Some(
                "pixels that only antialiasing sub-samples see change (a thin or sub-pixel moving \
                 object)",
            ),
            Marks::Silhouette | Marks::Boxes => {
                Some("the moving objects' shadows, reflections and refractions")
            }
        }
    }

    /// Whether the probes render the boxes alone, without the scene's other objects and
    /// lights.
    pub fn boxes_alone(self) -> bool {
        matches!(self, Marks::Silhouette | Marks::Boxes)
    }

    /// The probes' POV-Ray arguments besides their scene (`antialias`: the user antialiases),
    /// at `low` resolution (`auto`'s estimate) or the user's: 16 bits per channel, and every
    /// sample position the final render may trace (threshold 0) or one sample per pixel.
    pub fn probe_args(self, antialias: bool, low: Option<(u32, u32)>) -> Vec<String> {
        let mut args = vec!["+FN16".to_string()];
        if let Some((w, h)) = low {
            args.push(format!("+W{w}"));
            args.push(format!("+H{h}"));
        }
        match self {
            Marks::Exact if antialias => args.push("Antialias_Threshold=0".into()),
            Marks::Exact => {}
            Marks::Centre | Marks::Silhouette | Marks::Boxes => args.push("-A".into()),
        }
        args
    }
}

impl std::fmt::Display for Marks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_only_exact_is_exact() {
        for m in Marks::ALL {
            assert_eq!(Marks::from_name(m.name()), Some(m));
            assert_eq!(m.is_exact(), m.misses().is_none());
        }
        assert_eq!(Marks::from_name("center"), None);
        assert_eq!(Marks::default(), Marks::Exact);
    }

    #[test]
    fn exact_probes_trace_every_sample_the_others_one() {
        assert_eq!(
            Marks::Exact.probe_args(true, None),
            ["+FN16", "Antialias_Threshold=0"]
        );
        assert_eq!(Marks::Exact.probe_args(false, None), ["+FN16"]);
        assert_eq!(
            Marks::Centre.probe_args(true, Some((8, 6))),
            ["+FN16", "+W8", "+H6", "-A"]
        );
        assert_eq!(Marks::Silhouette.probe_args(false, None), ["+FN16", "-A"]);
        assert!(Marks::Silhouette.boxes_alone() && !Marks::Centre.boxes_alone());
    }
}
