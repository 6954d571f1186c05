//! The demo's plan: data, not code. The built-in plans are `configs/demo/full.toml` and
//! `configs/demo/quick.toml` (compiled in, so the binary runs from any directory); a user's copy
//! is read with `vidloc demo --plan FILE`. A `[scene.<name>]` table overrides keys of the plan
//! for one scene.

use std::path::{Path, PathBuf};

use serde::Deserialize;
use vidloc_forest::{ForestConfig, LocalizeConfig, RansacConfig, TemporalConfig, TreeConfig};
use vidloc_nn::config::{CheckpointChoice, LrSchedule, ModelKind, TrainConfig};
use vidloc_synth::{SceneChoice, SynthOptions};

use crate::AppError;

/// `configs/demo/full.toml`.
pub const FULL: &str = include_str!("../../../../configs/demo/full.toml");
/// `configs/demo/quick.toml`.
pub const QUICK: &str = include_str!("../../../../configs/demo/quick.toml");

/// `[frames]`: the network input.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FramesPlan {
    pub resize: u32,
    pub crop: [u32; 2],
}

/// `[network]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkPlan {
    pub feature_grid: [usize; 2],
    pub posenet_dropout: f64,
    pub vidloc_dropout: f64,
    /// LSTM hidden size per direction of the VidLoc heads (`model.hidden_size`).
    pub vidloc_hidden: usize,
}

/// `[clip]`: VidLoc's training clips.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClipPlan {
    pub length: usize,
    pub stride: usize,
    pub skip: usize,
    /// Clip lengths trained on (`clip.train_lengths`; empty, the default: `length` only).
    #[serde(default)]
    pub train_lengths: Vec<usize>,
}

/// `[train]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainPlan {
    pub models: Vec<ModelKind>,
    pub posenet_epochs: usize,
    pub vidloc_epochs: usize,
    pub mixture_epochs: usize,
    pub posenet_batch: usize,
    pub clip_batch: usize,
    pub learning_rate: f64,
    pub alpha_rotation: f64,
    pub feature_views: usize,
    pub feature_dropout: f64,
    /// Which epoch of every run is its model (`train.checkpoint`).
    pub checkpoint: CheckpointChoice,
    /// The last this many training walks are held out whole for validation (the smoothing λ,
    /// VidLoc's window). Default 1.
    #[serde(default = "one_walk")]
    pub validation_walks: usize,
}

fn one_walk() -> usize {
    1
}

/// `[eval]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalPlan {
    pub mc_samples: usize,
    pub windows: Vec<usize>,
    pub study_windows: Vec<usize>,
    /// Window lengths of the outdoor trajectory figures (VidLoc's estimated trajectories over
    /// the ground truth per test sequence; error CDF and histogram at the longest). Empty (the
    /// default): none.
    #[serde(default)]
    pub trajectories: Vec<usize>,
}

/// `[forest]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForestPlan {
    pub trees: usize,
    pub frames_per_tree: usize,
    pub pixels_per_frame: usize,
    /// Training frames whose pixels refill each tree's leaves (all when there are fewer; 0:
    /// the tree's own frames) and pixels drawn from each ([`ForestConfig`]).
    pub refill_frames: usize,
    pub refill_pixels_per_frame: usize,
    pub max_depth: usize,
    /// Candidate split features tried at each node ([`TreeConfig::features_per_node`]).
    pub features_per_node: usize,
    pub localize_pixels: usize,
    /// A pose needs at least this many inliers …
    pub min_inliers: usize,
    /// … and at least this share of the sampled pixels as inliers.
    pub min_inlier_fraction: f64,
    /// Also the row `SCoRe Forest + temporal` (the temporal model at its defaults, which were
    /// chosen on held-out training walks), from the same localization pass: the plain row is
    /// its RANSAC winners. Default false.
    #[serde(default)]
    pub temporal: bool,
    /// The temporal model's settings (`[forest.temporal_model]`; keys left out, or the whole
    /// table, keep [`TemporalConfig::default`]).
    #[serde(default)]
    pub temporal_model: TemporalConfig,
}

/// The plan of one scene (the file's keys with that scene's overrides applied).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// `[synth]`: the rendered scene (`seed` and `force` are set by the demo).
    pub synth: SynthOptions,
    pub frames: FramesPlan,
    pub network: NetworkPlan,
    pub clip: ClipPlan,
    pub train: TrainPlan,
    pub eval: EvalPlan,
    pub forest: ForestPlan,
}

/// A plan file: the common plan and per-scene overrides.
#[derive(Debug, Clone)]
pub struct PlanFile {
    path: PathBuf,
    base: toml::Table,
    scenes: toml::Table,
}

fn plan_error(path: &Path, source: toml::de::Error) -> AppError {
    AppError::Plan {
        path: path.to_path_buf(),
        source: Box::new(source),
    }
}

/// `over`'s keys replace `base`'s; tables are merged key by key.
fn merge(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

impl PlanFile {
    /// The built-in plan (`quick`: `configs/demo/quick.toml`, else `full.toml`).
    pub fn builtin(quick: bool) -> Result<PlanFile, AppError> {
        let (name, text) = if quick {
            ("quick.toml", QUICK)
        } else {
            ("full.toml", FULL)
        };
        PlanFile::parse(&Path::new("<built-in>/configs/demo").join(name), text)
    }

    /// Read a plan file.
    pub fn read(path: &Path) -> Result<PlanFile, AppError> {
        let text = std::fs::read_to_string(path).map_err(|e| AppError::io(path, e))?;
        PlanFile::parse(path, &text)
    }

    /// Parse the text of a plan file; every scene's plan is checked here.
    pub fn parse(path: &Path, text: &str) -> Result<PlanFile, AppError> {
        let mut base: toml::Table = toml::from_str(text).map_err(|e| plan_error(path, e))?;
        let scenes = match base.remove("scene") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(_) => {
                return Err(AppError::Invalid(format!(
                    "demo plan {}: `scene` must be a table of per-scene overrides",
                    path.display()
                )));
            }
        };
        let file = PlanFile {
            path: path.to_path_buf(),
            base,
            scenes,
        };
        for name in file.scenes.keys() {
            let scene: SceneChoice = name.parse().map_err(|e| {
                AppError::Invalid(format!("demo plan {}: [scene.{name}]: {e}", path.display()))
            })?;
            file.for_scene(scene)?;
        }
        file.common()?;
        Ok(file)
    }

    /// The plan without any scene's overrides.
    pub fn common(&self) -> Result<Plan, AppError> {
        toml::Value::Table(self.base.clone())
            .try_into()
            .map_err(|e| plan_error(&self.path, e))
    }

    /// The plan of `scene`.
    pub fn for_scene(&self, scene: SceneChoice) -> Result<Plan, AppError> {
        let mut table = self.base.clone();
        match self.scenes.get(scene.name()) {
            Some(toml::Value::Table(over)) => merge(&mut table, over),
            Some(_) => {
                return Err(AppError::Invalid(format!(
                    "demo plan {}: scene.{} must be a table",
                    self.path.display(),
                    scene.name()
                )));
            }
            None => {}
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e| plan_error(&self.path, e))
    }
}

impl Plan {
    /// The renderer's options.
    pub fn synth_options(&self, seed: u64) -> SynthOptions {
        SynthOptions {
            seed,
            force: true,
            ..self.synth.clone()
        }
    }

    /// The forest's training options.
    pub fn forest_config(&self, seed: u64) -> ForestConfig {
        ForestConfig {
            trees: self.forest.trees,
            frames_per_tree: self.forest.frames_per_tree,
            pixels_per_frame: self.forest.pixels_per_frame,
            refill_frames: self.forest.refill_frames,
            refill_pixels_per_frame: self.forest.refill_pixels_per_frame,
            tree: TreeConfig {
                max_depth: self.forest.max_depth,
                features_per_node: self.forest.features_per_node,
                ..TreeConfig::default()
            },
            seed,
        }
    }

    /// The forest's localization options.
    pub fn localize_config(&self) -> LocalizeConfig {
        let defaults = LocalizeConfig::default();
        LocalizeConfig {
            pixels: self.forest.localize_pixels,
            ransac: RansacConfig {
                min_inliers: self.forest.min_inliers,
                min_inlier_fraction: self.forest.min_inlier_fraction,
                ..defaults.ransac
            },
        }
    }

    /// The models trained, in training order (PoseNet first: the others start from it).
    pub fn models(&self) -> Vec<(ModelKind, usize)> {
        [
            (ModelKind::PoseNet, self.train.posenet_epochs),
            (ModelKind::VidLoc, self.train.vidloc_epochs),
            (ModelKind::VidLocMdn, self.train.mixture_epochs),
        ]
        .into_iter()
        .filter(|(k, _)| self.train.models.contains(k))
        .collect()
    }

    /// The training config of `kind`; sequence models start from (and freeze) the backbone of
    /// the PoseNet run in `posenet_run`, which is trained first. VidLoc heads train on features
    /// of the frozen PoseNet backbone (see `vidloc_nn::train::features`): many cheap steps over
    /// long clips, where end-to-end training on two CPU cores gets a few hundred steps and never
    /// learns the temporal context.
    pub fn train_config(
        &self,
        kind: ModelKind,
        epochs: usize,
        data: &Path,
        posenet_run: &Path,
        seed: u64,
    ) -> TrainConfig {
        let mut c = TrainConfig {
            seed,
            ..TrainConfig::default()
        };
        let t = &self.train;
        c.model.kind = kind;
        c.data.path = data.to_path_buf();
        c.data.resize = self.frames.resize;
        c.data.crop = self.frames.crop;
        c.clip.length = self.clip.length;
        c.clip.stride = self.clip.stride;
        c.clip.skip = self.clip.skip;
        c.clip.train_lengths = self.clip.train_lengths.clone();
        c.model.feature_grid = self.network.feature_grid;
        c.augment.random_crop = false;
        c.train.lr_schedule = LrSchedule::Cosine;
        if kind == ModelKind::PoseNet {
            c.model.dropout = self.network.posenet_dropout;
            c.train.batch_size = t.posenet_batch;
        } else {
            c.model.init_backbone_from = Some(posenet_run.to_path_buf());
            c.model.freeze_backbone = true;
            c.model.dropout = self.network.vidloc_dropout;
            c.model.hidden_size = self.network.vidloc_hidden;
            c.train.feature_views = t.feature_views;
            c.train.feature_dropout = t.feature_dropout;
            c.train.batch_size = t.clip_batch;
        }
        c.train.epochs = epochs;
        c.train.learning_rate = t.learning_rate;
        c.train.alpha_rotation = t.alpha_rotation;
        c.train.checkpoint = t.checkpoint;
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vidloc_synth::Preset;

    #[test]
    fn builtin_plans_parse_and_scenes_override() {
        for quick in [false, true] {
            let file = PlanFile::builtin(quick).unwrap();
            let aliased = file.for_scene(SceneChoice::Indoor(Preset::Aliased)).unwrap();
            assert!(aliased.train.models.contains(&ModelKind::VidLocMdn));
            assert!(!aliased.eval.study_windows.is_empty());
            let room = file.for_scene(SceneChoice::Indoor(Preset::Room)).unwrap();
            assert!(!room.train.models.contains(&ModelKind::VidLocMdn));
            assert!(room.eval.trajectories.is_empty());
            // The street: the paper's outdoor figures at T = 10, 20, 50, 100 (quick: shorter).
            let street = file.for_scene(SceneChoice::Street).unwrap();
            assert!(!street.eval.trajectories.is_empty());
            assert!(!street.train.models.contains(&ModelKind::VidLocMdn));
            // The full demo has the row "SCoRe Forest + temporal"; the quick one keeps its columns.
            assert_eq!(aliased.forest.temporal, !quick);
        }
        let full = PlanFile::builtin(false).unwrap();
        assert_eq!(
            full.for_scene(SceneChoice::Indoor(Preset::Room))
                .unwrap()
                .synth
                .sequences,
            18
        );
        assert_eq!(
            full.for_scene(SceneChoice::Street).unwrap().eval.trajectories,
            [10, 20, 50, 100]
        );
        assert_eq!(full.common().unwrap().synth.sequences, 9);
    }

    #[test]
    fn unknown_keys_and_scenes_are_errors() {
        let bad_key = FULL.replace("[forest]\n", "[forest]\nleaves = 3\n");
        let e = PlanFile::parse(Path::new("p.toml"), &bad_key).unwrap_err();
        let chain: Vec<String> = std::iter::successors(Some(&e as &dyn std::error::Error), |e| e.source())
            .map(|e| e.to_string())
            .collect();
        assert!(chain.join(": ").contains("leaves"), "{chain:?}");
        // The temporal model's table: keys given override the defaults, unknown ones are errors.
        let temporal = format!("{FULL}\n[scene.aliased.forest.temporal_model]\nskip_cost = 2.0\n");
        let file = PlanFile::parse(Path::new("p.toml"), &temporal).unwrap();
        let model = file
            .for_scene(SceneChoice::Indoor(Preset::Aliased))
            .unwrap()
            .forest
            .temporal_model;
        assert_eq!(
            model,
            TemporalConfig {
                skip_cost: 2.0,
                ..TemporalConfig::default()
            }
        );
        let room = file.for_scene(SceneChoice::Indoor(Preset::Room)).unwrap();
        assert_eq!(room.forest.temporal_model, TemporalConfig::default());
        let typo = format!("{FULL}\n[scene.aliased.forest.temporal_model]\nskip = 2.0\n");
        let e = PlanFile::parse(Path::new("p.toml"), &typo).unwrap_err();
        assert!(format!("{e:?}").contains("unknown field `skip`"), "{e:?}");
        let bad_scene = format!("{FULL}\n[scene.kitchen.synth]\nframes = 3\n");
        let e = PlanFile::parse(Path::new("p.toml"), &bad_scene).unwrap_err();
        assert!(e.to_string().contains("kitchen"), "{e}");
    }
}
