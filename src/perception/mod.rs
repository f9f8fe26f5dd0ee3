//! Perception like a robot's: a simulated 2D lidar and the pipeline from its
//! scans to the robot's beliefs (docs/perception.md).
//!
//! * [`lidar`]: rays cast exactly against the truth grid (closed squares,
//!   Amanatides-Woo traversal) and every obstacle disc at its present
//!   position, so walls and movers occlude; seeded range noise and dropout.
//! * [`tracking`]: returns not explained by the robot's known map are
//!   clustered (distance gap), circle-fitted, associated across scans (gated
//!   global nearest neighbour) and tracked by constant-velocity Kalman
//!   filters with birth, M-of-N confirmation and deletion.
//! * [`metrics`]: tracks against the truth (position and velocity RMSE, the
//!   longest time a mover near the robot stayed untracked).
//!
//! [`LidarParams`] is the resolved `[sensing]` lidar configuration: a
//! datasheet preset ([`Preset`]) with the file's keys over it.
//! [`crate::sim::LidarSensor`] runs the whole pipeline behind the
//! [`crate::sim::Sensor`] trait.

pub mod lidar;
pub mod metrics;
pub mod tracking;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::SensingSpec;

/// The sensor model of `[sensing] model`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensingModel {
    /// The paper's exact sensing (the default): every unknown circle and
    /// cell within R_s, exactly, through walls.
    Exact,
    /// The simulated lidar and the tracker.
    Lidar,
}

/// The valid values of `sensing.model`.
pub const MODELS: &str = "\"exact\" or \"lidar\"";

/// A sensor preset, from its datasheet (docs/perception.md cites the figures).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// ROBOTIS LDS-01 (HLS-LFCD2), the TurtleBot3's lidar.
    Lds01,
    /// Slamtec RPLIDAR A1 (A1M8).
    RplidarA1,
    /// Hokuyo UST-10LX.
    HokuyoUst10lx,
}

/// The preset names, as `sensing.preset` takes them.
pub const PRESETS: [&str; 3] = ["lds-01", "rplidar-a1", "hokuyo-ust-10lx"];

impl Preset {
    /// The preset of a name, if it is one of [`PRESETS`].
    pub fn of(name: &str) -> Option<Preset> {
        match name {
            "lds-01" => Some(Preset::Lds01),
            "rplidar-a1" => Some(Preset::RplidarA1),
            "hokuyo-ust-10lx" => Some(Preset::HokuyoUst10lx),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Lds01 => PRESETS[0],
            Preset::RplidarA1 => PRESETS[1],
            Preset::HokuyoUst10lx => PRESETS[2],
        }
    }

    /// The datasheet figures as lidar parameters. A "±" precision or
    /// accuracy figure is taken as one standard deviation (conservative).
    pub fn params(self) -> LidarParams {
        match self {
            // 360 samples per revolution (1 deg), 300 rpm = 5 Hz,
            // 120-3500 mm; precision ±10 mm below 0.5 m, ±3.5 % above.
            Preset::Lds01 => LidarParams {
                preset: Some(self),
                beams: 360,
                fov_deg: 360.0,
                range_min: 0.12,
                range_max: 3.5,
                noise_std: 0.010,
                noise_rel: 0.035,
                dropout: 0.0,
                rate_hz: 5.0,
                point_radius: POINT_RADIUS,
            },
            // 360 samples per scan at the typical 5.5 Hz (1 deg),
            // 0.15-12 m; resolution < 0.5 mm below 1.5 m, < 1 % of the
            // distance over the whole range.
            Preset::RplidarA1 => LidarParams {
                preset: Some(self),
                beams: 360,
                fov_deg: 360.0,
                range_min: 0.15,
                range_max: 12.0,
                noise_std: 0.0005,
                noise_rel: 0.01,
                dropout: 0.0,
                rate_hz: 5.5,
                point_radius: POINT_RADIUS,
            },
            // 270 deg at 0.25 deg (1081 steps), 25 ms per scan (40 Hz),
            // 0.06-10 m, accuracy ±40 mm.
            Preset::HokuyoUst10lx => LidarParams {
                preset: Some(self),
                beams: 1081,
                fov_deg: 270.0,
                range_min: 0.06,
                range_max: 10.0,
                noise_std: 0.040,
                noise_rel: 0.0,
                dropout: 0.0,
                rate_hz: 40.0,
                point_radius: POINT_RADIUS,
            },
        }
    }
}

/// The resolved lidar: a preset (LDS-01 unless `sensing.preset` names
/// another) with every key the file gives over it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LidarParams {
    /// The preset it started from.
    #[serde(skip)]
    pub preset: Option<Preset>,
    /// Beams per scan, evenly spread over the field of view.
    pub beams: usize,
    /// Field of view, degrees in (0, 360], centred on the heading.
    pub fov_deg: f64,
    /// Returns closer than this are lost, metres.
    pub range_min: f64,
    /// Returns farther than this are lost, metres.
    pub range_max: f64,
    /// Range noise, standard deviation in metres (the constant part).
    pub noise_std: f64,
    /// Range noise proportional to the range (standard deviation per metre);
    /// the two parts add in quadrature.
    pub noise_rel: f64,
    /// Probability that a beam returns nothing, in [0, 1).
    pub dropout: f64,
    /// Scans per second; the navigator sees at most one scan per control
    /// cycle.
    pub rate_hz: f64,
    /// The radius at which the rays meet an obstacle disc smaller than it,
    /// metres: a point obstacle (radius 0), which no ray of zero width
    /// could hit, is a thin post to the lidar. Only what the rays see; the
    /// obstacle's own radius stays the collision's. A record written before
    /// the key existed reads as 0 (its rays met discs as they were).
    #[serde(default)]
    pub point_radius: f64,
}

/// The lidar's [`LidarParams::point_radius`] in every preset: a point
/// obstacle stands for a pole or a table leg about 0.1 m across.
pub const POINT_RADIUS: f64 = 0.05;

impl LidarParams {
    /// The range noise's standard deviation at range `r`.
    pub fn sigma(&self, r: f64) -> f64 {
        self.noise_std.hypot(self.noise_rel * r)
    }

    /// The angle of beam `i` relative to the heading, radians: beams spread
    /// evenly over the field of view, the first at its right edge; a full
    /// circle does not repeat its first beam.
    pub fn beam_angle(&self, i: usize) -> f64 {
        let fov = self.fov_deg.to_radians();
        if self.fov_deg >= 360.0 {
            -std::f64::consts::PI + fov * i as f64 / self.beams as f64
        } else if self.beams == 1 {
            0.0
        } else {
            -fov / 2.0 + fov * i as f64 / (self.beams - 1) as f64
        }
    }

    /// True when the field of view is a full circle (the first and last
    /// beams are neighbours).
    pub fn full_circle(&self) -> bool {
        self.fov_deg >= 360.0
    }

    /// The sensing model and lidar of a `[sensing]` section, validated:
    /// `Ok(None)` for the exact sensor. Every error names its field and the
    /// valid range.
    pub fn from_spec(spec: &SensingSpec) -> Result<Option<LidarParams>> {
        let model = match spec.model.as_deref() {
            None | Some("exact") => SensingModel::Exact,
            Some("lidar") => SensingModel::Lidar,
            Some(other) => {
                return Err(Error::bad_input(format!(
                    "unknown sensing model {other:?}, expected {MODELS}"
                ))
                .with_field("sensing.model"));
            }
        };
        let lidar_keys: [(&str, bool); 10] = [
            ("preset", spec.preset.is_some()),
            ("beams", spec.beams.is_some()),
            ("fov_deg", spec.fov_deg.is_some()),
            ("range_min", spec.range_min.is_some()),
            ("range_max", spec.range_max.is_some()),
            ("noise_std", spec.noise_std.is_some()),
            ("noise_rel", spec.noise_rel.is_some()),
            ("dropout", spec.dropout.is_some()),
            ("rate_hz", spec.rate_hz.is_some()),
            ("point_radius", spec.point_radius.is_some()),
        ];
        if model == SensingModel::Exact {
            if let Some((key, _)) = lidar_keys.iter().find(|(_, set)| *set) {
                return Err(Error::bad_input(format!(
                    "a lidar key needs model = \"lidar\" (the model is \"exact\"); \
                     expected sensing.{key} only with sensing.model = \"lidar\""
                ))
                .with_field(format!("sensing.{key}")));
            }
            return Ok(None);
        }
        let preset = match spec.preset.as_deref() {
            None => Preset::Lds01,
            Some(name) => Preset::of(name).ok_or_else(|| {
                Error::bad_input(format!(
                    "unknown preset {name:?}, expected one of {}",
                    PRESETS
                        .iter()
                        .map(|p| format!("\"{p}\""))
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
                .with_field("sensing.preset")
            })?,
        };
        let mut p = preset.params();
        if let Some(b) = spec.beams {
            if b == 0 || b > MAX_BEAMS {
                return Err(Error::out_of_range_count(
                    "sensing.beams",
                    b as u64,
                    &format!("[1, {MAX_BEAMS}]"),
                ));
            }
            p.beams = b;
        }
        if let Some(f) = spec.fov_deg {
            if !(f > 0.0 && f <= 360.0) {
                return Err(Error::out_of_range("sensing.fov_deg", f, "(0, 360]"));
            }
            p.fov_deg = f;
        }
        if let Some(r) = spec.range_min {
            non_negative("sensing.range_min", r)?;
            p.range_min = r;
        }
        if let Some(r) = spec.range_max {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::out_of_range("sensing.range_max", r, "(0, inf)"));
            }
            p.range_max = r;
        }
        if p.range_min >= p.range_max {
            let field = if spec.range_min.is_some() {
                "sensing.range_min"
            } else {
                "sensing.range_max"
            };
            return Err(Error::bad_input(format!(
                "range_min {} must be below range_max {}",
                p.range_min, p.range_max
            ))
            .with_field(field));
        }
        if let Some(s) = spec.noise_std {
            non_negative("sensing.noise_std", s)?;
            p.noise_std = s;
        }
        if let Some(s) = spec.noise_rel {
            non_negative("sensing.noise_rel", s)?;
            p.noise_rel = s;
        }
        if let Some(d) = spec.dropout {
            if !(0.0..1.0).contains(&d) {
                return Err(Error::out_of_range("sensing.dropout", d, "[0, 1)"));
            }
            p.dropout = d;
        }
        if let Some(r) = spec.rate_hz {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::out_of_range("sensing.rate_hz", r, "(0, inf)"));
            }
            p.rate_hz = r;
        }
        if let Some(r) = spec.point_radius {
            if !(r.is_finite() && (0.0..=1.0).contains(&r)) {
                return Err(Error::out_of_range("sensing.point_radius", r, "[0, 1]"));
            }
            p.point_radius = r;
        }
        Ok(Some(p))
    }
}

/// The most beams a scan may have.
pub const MAX_BEAMS: usize = 100_000;

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::out_of_range(field, v, "[0, inf)"))
    }
}
