//! The study manifest `study.toml`: which captures make a study, the side, the Birds, and the
//! measurement-cycle windows of the neutral pose and of each digitised point. TOML through
//! serde, validated into a [`Manifest`]; errors name the line.

use std::ops::Range;

use dualeuler::anatomy::Side;
use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::{AnkleError, LANDMARK_NAMES};

/// The `format` key of every manifest.
pub const MANIFEST_FORMAT: &str = "dualeuler-ankle";
/// The manifest version this library reads and writes.
pub const MANIFEST_VERSION: u32 = 1;

/// A half-open range of measurement cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// First cycle.
    pub start: usize,
    /// One past the last cycle.
    pub end: usize,
}

/// A digitised point of the manifest.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DigitisedPoint {
    /// Its name (`MM`, `LM`, `HF`, `TT` for the landmarks).
    pub name: String,
    /// A shank landmark (`true`) or a foot marker.
    pub landmark: bool,
    /// The cycles of the `digitise` session during which the stylus pivots about it.
    pub window: Window,
}

/// The study manifest `study.toml`:
///
/// ```toml
/// format = "dualeuler-ankle"
/// version = 1
/// side = "right"            # or "left"
/// digitise = "digitise"     # capture stem of the digitising session
/// neutral = [0, 52]         # cycles [start, end) at the neutral pose
///
/// [birds]                   # FBB addresses
/// shank = 1
/// foot = 2
/// stylus = 3
///
/// [[points]]                # MM, LM, HF and TT as landmarks, each once;
/// name = "MM"               # at least three foot markers (kind = "marker")
/// kind = "landmark"
/// window = [68, 212]
///
/// [[trials]]
/// name = "trial1"
/// capture = "trial1"        # capture stem
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The leg.
    pub side: Side,
    /// FBB addresses of the shank, foot and stylus sensors.
    pub birds: [u8; 3],
    /// Capture stem of the digitising session.
    pub digitise: String,
    /// Cycles at the neutral pose.
    pub neutral: Window,
    /// Digitised landmarks and foot markers.
    pub points: Vec<DigitisedPoint>,
    /// Trials: name and capture stem.
    pub trials: Vec<(String, String)>,
}

/// The file's layout, as serde reads and writes it.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    format: Spanned<String>,
    version: Spanned<u32>,
    side: SideName,
    digitise: String,
    neutral: Spanned<[usize; 2]>,
    birds: Birds,
    points: Vec<PointEntry>,
    trials: Vec<TrialEntry>,
}

#[derive(Serialize, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum SideName {
    Right,
    Left,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Birds {
    shank: u8,
    foot: u8,
    stylus: u8,
}

#[derive(Serialize, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
enum PointKind {
    Landmark,
    Marker,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PointEntry {
    name: String,
    kind: PointKind,
    window: Spanned<[usize; 2]>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TrialEntry {
    name: String,
    capture: String,
}

/// The 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    1 + text.as_bytes()[..offset.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
}

impl Manifest {
    /// Parses and validates a manifest.
    ///
    /// # Errors
    ///
    /// [`AnkleError::Manifest`] with the line and what is wrong: TOML syntax, a missing or
    /// unknown key, a wrong `format` or `version`, an empty window (at their lines); a
    /// landmark not given once, fewer than three foot markers or no trial (at the last line).
    pub fn parse(text: &str) -> Result<Self, AnkleError> {
        let bad = |span: Range<usize>, message: String| AnkleError::Manifest {
            line: line_of(text, span.start),
            message,
        };
        let file: ManifestFile = toml::from_str(text)
            .map_err(|e| bad(e.span().unwrap_or(0..0), e.message().trim_end().to_string()))?;
        if file.format.get_ref() != MANIFEST_FORMAT {
            return Err(bad(
                file.format.span(),
                format!("format must be {MANIFEST_FORMAT:?}"),
            ));
        }
        if *file.version.get_ref() != MANIFEST_VERSION {
            return Err(bad(
                file.version.span(),
                format!(
                    "version {} is not {MANIFEST_VERSION}",
                    file.version.get_ref()
                ),
            ));
        }
        let window = |w: &Spanned<[usize; 2]>| {
            let [start, end] = *w.get_ref();
            if end <= start {
                Err(bad(w.span(), format!("empty window [{start}, {end})")))
            } else {
                Ok(Window { start, end })
            }
        };
        let points = file
            .points
            .iter()
            .map(|p| {
                Ok(DigitisedPoint {
                    name: p.name.clone(),
                    landmark: p.kind == PointKind::Landmark,
                    window: window(&p.window)?,
                })
            })
            .collect::<Result<Vec<_>, AnkleError>>()?;
        // what the whole file lacks is reported at its last line
        let last = |message: String| AnkleError::Manifest {
            line: text.lines().count().max(1),
            message,
        };
        for name in LANDMARK_NAMES {
            if points
                .iter()
                .filter(|p| p.landmark && p.name == name)
                .count()
                != 1
            {
                return Err(last(format!("landmark {name} must be given once")));
            }
        }
        if points.iter().filter(|p| !p.landmark).count() < 3 {
            return Err(last("at least three foot markers are needed".into()));
        }
        if file.trials.is_empty() {
            return Err(last("no trial".into()));
        }
        Ok(Self {
            side: match file.side {
                SideName::Right => Side::Right,
                SideName::Left => Side::Left,
            },
            birds: [file.birds.shank, file.birds.foot, file.birds.stylus],
            digitise: file.digitise,
            neutral: window(&file.neutral)?,
            points,
            trials: file
                .trials
                .into_iter()
                .map(|t| (t.name, t.capture))
                .collect(),
        })
    }

    /// The manifest as TOML, as [`Manifest::parse`] reads it.
    ///
    /// # Errors
    /// The serialiser's, which the manifest's plain strings, integers and arrays do not meet.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        let window = |w: Window| Spanned::new(0..0, [w.start, w.end]);
        let file = ManifestFile {
            format: Spanned::new(0..0, MANIFEST_FORMAT.to_string()),
            version: Spanned::new(0..0, MANIFEST_VERSION),
            side: match self.side {
                Side::Right => SideName::Right,
                Side::Left => SideName::Left,
            },
            digitise: self.digitise.clone(),
            neutral: window(self.neutral),
            birds: Birds {
                shank: self.birds[0],
                foot: self.birds[1],
                stylus: self.birds[2],
            },
            points: self
                .points
                .iter()
                .map(|p| PointEntry {
                    name: p.name.clone(),
                    kind: if p.landmark {
                        PointKind::Landmark
                    } else {
                        PointKind::Marker
                    },
                    window: window(p.window),
                })
                .collect(),
            trials: self
                .trials
                .iter()
                .map(|(name, capture)| TrialEntry {
                    name: name.clone(),
                    capture: capture.clone(),
                })
                .collect(),
        };
        toml::to_string(&file)
    }
}
