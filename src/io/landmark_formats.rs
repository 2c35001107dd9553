//! Other tools' landmark files (DESIGN §4), read and written beside `facefit-landmarks/1`, chosen by
//! extension: MeshLab PickPoints `.pp` (`<point x= y= z= name=/>`, 3D only) and `.csv` with a header
//! row, `name,x,y,z` (3D) or `name,u,v` (pixels on the scan's texture; the CSV does not name the
//! image). Numbers are written in Rust's shortest round-trip form, so a file converted and read back
//! gives the same `f32`s. `LandmarksFile::load` and `save` live here too: they choose among these and
//! `facefit-landmarks/1` by extension. Imports `io::landmarks`, never the other way.

use std::collections::BTreeMap;
use std::path::Path;

use super::landmarks::{
    LandmarkImage, LandmarksFile, ParseProblem, LANDMARKS_FORMAT, LANDMARK_NAMES,
};
use super::FileError;

/// A landmark file's format, by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LandmarkFormat {
    /// `facefit-landmarks/1` JSON (any extension but the two below).
    Facefit,
    /// MeshLab PickPoints, `.pp`.
    PickPoints,
    /// Comma-separated values, `.csv`.
    Csv,
}

impl LandmarkFormat {
    /// The format of `path`, by its extension.
    pub fn of(path: &Path) -> Self {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .as_deref()
        {
            Some("pp") => LandmarkFormat::PickPoints,
            Some("csv") => LandmarkFormat::Csv,
            _ => LandmarkFormat::Facefit,
        }
    }
}

/// Reading and writing a landmarks file in any of its formats (`LandmarkFormat::of` its path).
impl LandmarksFile {
    /// Reads and checks a landmarks file: the format tag, known names, finite values, and that every
    /// landmark is given one way or the other. `.pp` (MeshLab PickPoints) and `.csv` are read as those
    /// formats; CSV pixels come without their image, which the caller supplies.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| FileError::new(path, format!("cannot read: {e}")))?;
        let parsed = match LandmarkFormat::of(path) {
            LandmarkFormat::Facefit => Self::parse(&text),
            LandmarkFormat::PickPoints => parse_pick_points(&text),
            LandmarkFormat::Csv => parse_csv(&text),
        };
        parsed.map_err(|message| match message {
            ParseProblem::Json { line, message } => FileError::at_line(path, line, message),
            ParseProblem::Content(message) => FileError::new(path, message),
        })
    }

    /// Writes the file (atomically) in the format `path`'s extension names.
    pub fn save(&self, path: &Path) -> Result<(), FileError> {
        let text = match LandmarkFormat::of(path) {
            LandmarkFormat::Facefit => Ok(self.to_json()),
            LandmarkFormat::PickPoints => pick_points_text(self),
            LandmarkFormat::Csv => Ok(csv_text(self)),
        }
        .map_err(|m| FileError::new(path, m))?;
        super::atomic::write_atomic_bytes(path, text.as_bytes())
            .map_err(|e| FileError::new(path, format!("cannot write: {e}")))
    }
}

fn content(message: impl Into<String>) -> ParseProblem {
    ParseProblem::Content(message.into())
}

/// The attributes of one XML start tag's text (`x="1" name='a'`).
fn attributes(tag: &str) -> Result<BTreeMap<String, String>, String> {
    let mut out = BTreeMap::new();
    let mut rest = tag.trim();
    while !rest.is_empty() {
        let eq = rest
            .find('=')
            .ok_or_else(|| format!("attribute without a value in <{tag}>"))?;
        let key = rest[..eq].trim().to_ascii_lowercase();
        let after = rest[eq + 1..].trim_start();
        let quote = after
            .chars()
            .next()
            .filter(|c| *c == '"' || *c == '\'')
            .ok_or_else(|| format!("attribute {key} is not quoted in <{tag}>"))?;
        let end = after[1..]
            .find(quote)
            .ok_or_else(|| format!("attribute {key} is not closed in <{tag}>"))?;
        out.insert(key, after[1..1 + end].to_string());
        rest = after[end + 2..].trim_start();
    }
    Ok(out)
}

/// A name MeshLab gives a point the user did not name: empty, or its number.
fn unnamed(name: &str) -> bool {
    name.trim().is_empty() || name.trim().chars().all(|c| c.is_ascii_digit())
}

/// Puts `points` (in file order, with their names) under facefit's names: all named with them, or
/// all unnamed and exactly six, taken in the order of `LANDMARK_NAMES`.
fn named<T>(points: Vec<(String, T)>) -> Result<BTreeMap<String, T>, ParseProblem> {
    if points.iter().all(|(n, _)| unnamed(n)) {
        if points.len() != LANDMARK_NAMES.len() {
            return Err(content(format!(
                "{} unnamed points; unnamed points are taken in order as {}, so there must be six",
                points.len(),
                LANDMARK_NAMES.join(", ")
            )));
        }
        return Ok(LANDMARK_NAMES
            .iter()
            .map(|n| n.to_string())
            .zip(points.into_iter().map(|(_, p)| p))
            .collect());
    }
    // Name the point that is neither facefit's nor unnamed, else the first unnamed one.
    let foreign = |n: &String| !LANDMARK_NAMES.contains(&n.trim()) && !unnamed(n);
    if let Some((name, _)) = points
        .iter()
        .find(|(n, _)| foreign(n))
        .or_else(|| points.iter().find(|(n, _)| unnamed(n)))
    {
        return Err(content(format!(
            "point {:?} is not one of facefit's landmarks ({}); name every point so, or none \
             (then the first six are taken in that order)",
            name.trim(),
            LANDMARK_NAMES.join(", ")
        )));
    }
    let mut out = BTreeMap::new();
    for (name, p) in points {
        let name = name.trim().to_string();
        if out.insert(name.clone(), p).is_some() {
            return Err(content(format!("landmark {name:?} is given twice")));
        }
    }
    Ok(out)
}

fn number(text: &str, what: &str) -> Result<f32, ParseProblem> {
    text.trim()
        .parse::<f32>()
        .map_err(|_| content(format!("{what} {:?} is not a number", text.trim())))
}

/// Reads MeshLab PickPoints XML.
pub fn parse_pick_points(text: &str) -> Result<LandmarksFile, ParseProblem> {
    if !text.contains("<PickedPoints") {
        return Err(content(
            "not a MeshLab PickPoints file (no <PickedPoints> element)",
        ));
    }
    let mut points = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("<point") {
        let after = &rest[start + "<point".len()..];
        let end = after
            .find('>')
            .ok_or_else(|| content("a <point> element is not closed"))?;
        let tag = after[..end].trim_end_matches('/');
        let attrs = attributes(tag).map_err(content)?;
        let coordinate = |k: &str| -> Result<f32, ParseProblem> {
            let v = attrs
                .get(k)
                .ok_or_else(|| content(format!("a <point> has no {k}")))?;
            number(v, k)
        };
        let p = [coordinate("x")?, coordinate("y")?, coordinate("z")?];
        points.push((attrs.get("name").cloned().unwrap_or_default(), p));
        rest = &after[end..];
    }
    finish(LandmarksFile {
        format: LANDMARKS_FORMAT.into(),
        points3d: named(points)?,
        ..Default::default()
    })
}

/// Writes MeshLab PickPoints XML; only `points3d` can go there.
pub fn pick_points_text(file: &LandmarksFile) -> Result<String, String> {
    if file.points3d.len() < LANDMARK_NAMES.len() {
        return Err("PickPoints holds 3D points only, and these landmarks are pixels".into());
    }
    let mut out = String::from("<!DOCTYPE PickedPoints>\n<PickedPoints>\n");
    for name in LANDMARK_NAMES {
        let [x, y, z] = file.points3d[name];
        out.push_str(&format!(
            " <point x=\"{x:?}\" y=\"{y:?}\" z=\"{z:?}\" active=\"1\" name=\"{name}\"/>\n"
        ));
    }
    out.push_str("</PickedPoints>\n");
    Ok(out)
}

/// Reads CSV: a header `name,x,y,z` or `name,u,v`, then one row per landmark.
pub fn parse_csv(text: &str) -> Result<LandmarksFile, ParseProblem> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .enumerate()
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().ok_or_else(|| content("empty CSV"))?;
    let header: Vec<String> = header
        .split(',')
        .map(|h| h.trim().to_ascii_lowercase())
        .collect();
    let columns = match header.iter().map(String::as_str).collect::<Vec<_>>()[..] {
        ["name", "x", "y", "z"] => 3,
        ["name", "u", "v"] => 2,
        _ => {
            return Err(content(format!(
                "the header is {:?}; expected name,x,y,z or name,u,v",
                header.join(",")
            )))
        }
    };
    let mut rows = Vec::new();
    for (i, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != columns + 1 {
            return Err(ParseProblem::Json {
                line: i + 1,
                message: format!("{} fields, expected {}", fields.len(), columns + 1),
            });
        }
        let values = fields[1..]
            .iter()
            .zip(&header[1..])
            .map(|(v, h)| number(v, h))
            .collect::<Result<Vec<f32>, _>>()
            .map_err(|e| match e {
                ParseProblem::Content(message) => ParseProblem::Json {
                    line: i + 1,
                    message,
                },
                other => other,
            })?;
        rows.push((fields[0].trim().trim_matches('"').to_string(), values));
    }
    let rows = named(rows)?;
    let mut file = LandmarksFile {
        format: LANDMARKS_FORMAT.into(),
        ..Default::default()
    };
    for (name, v) in rows {
        // Every row has the header's columns, so one of the two.
        match v[..] {
            [x, y, z] => {
                file.points3d.insert(name, [x, y, z]);
            }
            [u, v] => {
                file.pixels.insert(name, [u, v]);
            }
            _ => {}
        }
    }
    finish(file)
}

/// Writes CSV: `name,x,y,z` for 3D points, else `name,u,v` for pixels (the image is not recorded).
pub fn csv_text(file: &LandmarksFile) -> String {
    let mut out = String::new();
    if file.points3d.len() >= LANDMARK_NAMES.len() {
        out.push_str("name,x,y,z\n");
        for name in LANDMARK_NAMES {
            let [x, y, z] = file.points3d[name];
            out.push_str(&format!("{name},{x:?},{y:?},{z:?}\n"));
        }
    } else {
        out.push_str("name,u,v\n");
        for name in LANDMARK_NAMES {
            if let Some([u, v]) = file.pixels.get(name) {
                out.push_str(&format!("{name},{u:?},{v:?}\n"));
            }
        }
    }
    out
}

/// The checks every landmarks file passes, but that pixels from a CSV may lack their image (the
/// caller puts them on the scan's texture).
fn finish(file: LandmarksFile) -> Result<LandmarksFile, ParseProblem> {
    let mut probe = file.clone();
    if probe.image.is_none() && !probe.pixels.is_empty() {
        probe.image = Some(LandmarkImage {
            path: String::new(),
            width: 1,
            height: 1,
        });
    }
    LandmarksFile::parse(&probe.to_json())?;
    Ok(file)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn six() -> LandmarksFile {
        let mut f = LandmarksFile {
            format: LANDMARKS_FORMAT.into(),
            ..Default::default()
        };
        for (i, n) in LANDMARK_NAMES.iter().enumerate() {
            let t = i as f32;
            f.points3d
                .insert(n.to_string(), [t * 0.1 + 1e-7, -t / 3.0, 12.345_678 + t]);
        }
        f
    }

    #[test]
    fn pick_points_and_csv_round_trip_bit_for_bit() {
        let f = six();
        assert_eq!(
            parse_pick_points(&pick_points_text(&f).unwrap()).unwrap(),
            f
        );
        assert_eq!(parse_csv(&csv_text(&f)).unwrap(), f);
    }

    #[test]
    fn meshlab_points_without_facefit_names_are_taken_in_order() {
        let text = r#"<!DOCTYPE PickedPoints>
<PickedPoints>
 <DocumentData><DataFileName name="head.ply"/></DocumentData>
 <point x="1" y="2" z="3" active="1" name="0"/>
 <point x="4" y="5" z="6" active="1" name="1"/>
 <point x='7' y='8' z='9' active="1" name="2"/>
 <point x="10" y="11" z="12" active="1" name="3"/>
 <point x="13" y="14" z="15" active="1" name="4"/>
 <point x="16" y="17" z="18" active="1" name="5"/>
</PickedPoints>"#;
        let f = parse_pick_points(text).unwrap();
        assert_eq!(f.points3d["right_eye_outer"], [1.0, 2.0, 3.0]);
        assert_eq!(f.points3d["left_eye_inner"], [7.0, 8.0, 9.0]);
        assert_eq!(f.points3d["mouth_left"], [16.0, 17.0, 18.0]);
        let ParseProblem::Content(m) =
            parse_pick_points(&text.replace("name=\"1\"", "name=\"nose tip\"")).unwrap_err()
        else {
            panic!()
        };
        assert!(m.contains("nose tip"), "{m}");
    }

    #[test]
    fn csv_pixels_parse_and_a_bad_row_names_its_line() {
        let text = "name,u,v\nright_eye_outer,10,20\nright_eye_inner,30,20\nleft_eye_inner,50,20\n\
                    left_eye_outer,70,20\nmouth_right,30,60\nmouth_left,50,60\n";
        let f = parse_csv(text).unwrap();
        assert_eq!(f.pixels["mouth_left"], [50.0, 60.0]);
        assert!(f.image.is_none());
        let bad = text.replace("30,60", "thirty,60");
        assert!(matches!(
            parse_csv(&bad).unwrap_err(),
            ParseProblem::Json { line: 6, .. }
        ));
        assert!(parse_csv("id,x,y,z\n").is_err());
    }
}
