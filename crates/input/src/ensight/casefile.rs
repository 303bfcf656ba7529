//! The EnSight Gold case file (`.case`, `.encas`): which geometry and variable files make up
//! the case, their time sets and file sets, and the file of each time step.
//!
//! Invariants: only `type: ensight gold` is accepted (EnSight 6 is refused with a message);
//! every time set has as many time values and file numbers as steps, times strictly increase;
//! a file name's first run of `*` is replaced by the step's file number, zero-padded to the
//! run's length; a file set puts the steps of a time set as `BEGIN TIME STEP` blocks into one
//! file (or several, by `filename index`). Lines that start with `#` are comments. Times in s
//! (the case's own unit, which for the CFD solvers sightline reads is s).
use crate::{InputError, Limits, Place};
use std::path::{Path, PathBuf};

/// One file entry: `model:` or a variable's `[ts] [fs] … file`.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSpec {
    /// Time set number.
    pub ts: Option<i64>,
    /// File set number.
    pub fs: Option<i64>,
    /// File name, relative to the case file's folder, wildcards kept.
    pub name: String,
    /// Line of the case file.
    pub line: usize,
}

/// One `VARIABLE` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// `scalar per node`, `vector per element`, `constant per case`, …
    pub kind: String,
    /// The variable's name (its description in the case file).
    pub name: String,
    /// Its file (the first one of complex variables); `None` for constants.
    pub file: Option<FileSpec>,
}

impl Variable {
    /// Scalars per node or per element: the variables sightline can use as fields.
    pub fn is_scalar_field(&self) -> bool {
        self.kind == "scalar per node" || self.kind == "scalar per element"
    }
}

/// A `TIME` set.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeSet {
    /// Its number.
    pub id: i64,
    /// Time of each step (s).
    pub times: Vec<f64>,
    /// File number of each step (wildcard replacement).
    pub numbers: Vec<i64>,
}

/// A `FILE` set: per file, its `filename index` (if any) and how many steps it holds.
#[derive(Debug, Clone, PartialEq)]
pub struct FileSet {
    /// Its number.
    pub id: i64,
    /// (filename index, steps) per file.
    pub files: Vec<(Option<i64>, usize)>,
}

/// A parsed case file.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseFile {
    /// The case file.
    pub path: PathBuf,
    /// `model:`.
    pub geometry: FileSpec,
    /// `change_coords_only` on the model line: later geometry steps hold coordinates only.
    pub change_coords_only: bool,
    /// Variables, in the file's order.
    pub variables: Vec<Variable>,
    /// Time sets.
    pub time_sets: Vec<TimeSet>,
    /// File sets.
    pub file_sets: Vec<FileSet>,
    /// Entries read but not used (measured particles, match files, …), for warnings.
    pub ignored: Vec<String>,
}

/// The file of one step: a whole file, or one `BEGIN TIME STEP` block of it.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct StepFile {
    /// The file.
    pub path: PathBuf,
    /// The block (0-based) in a single-file series.
    pub block: Option<usize>,
}

#[derive(PartialEq)]
enum Section {
    None,
    Format,
    Geometry,
    Variable,
    Time,
    File,
    Other,
}

#[derive(PartialEq, Clone, Copy)]
enum List {
    None,
    Times,
    Numbers,
}

/// Parses the text of a case file (`path` in messages; file names resolve beside it).
pub fn parse(path: &Path, text: &str, limits: &Limits) -> Result<CaseFile, InputError> {
    let err = |line: usize, m: String| InputError::malformed(path, Place::Line(line), m);
    let mut section = Section::None;
    let mut format_ok = false;
    let mut geometry: Option<(FileSpec, bool)> = None;
    let mut variables = Vec::new();
    let mut ignored = Vec::new();
    // Time sets as read: id, steps, start, increment, numbers, times, line.
    struct RawSet {
        id: i64,
        steps: Option<u64>,
        start: i64,
        incr: i64,
        numbers: Vec<i64>,
        times: Vec<f64>,
        line: usize,
    }
    let mut sets: Vec<RawSet> = Vec::new();
    let mut file_sets: Vec<FileSet> = Vec::new();
    let mut pending_index: Option<i64> = None;
    let mut list = List::None;
    let max_steps = limits.max_values.min(1 << 24);
    for (i, raw) in text.lines().enumerate() {
        let ln = i + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let upper = line.to_ascii_uppercase();
        let new_section = match upper.as_str() {
            "FORMAT" => Some(Section::Format),
            "GEOMETRY" => Some(Section::Geometry),
            "VARIABLE" => Some(Section::Variable),
            "TIME" => Some(Section::Time),
            "FILE" => Some(Section::File),
            "MATERIAL" | "BLOCK_CONTINUATION" | "SCRIPTS" => Some(Section::Other),
            _ => None,
        };
        if let Some(s) = new_section {
            if s == Section::Other {
                ignored.push(format!("the {line} section of the case file is not used"));
            }
            section = s;
            list = List::None;
            continue;
        }
        let (key, value) = match line.split_once(':') {
            Some((k, v)) => (
                k.trim()
                    .to_ascii_lowercase()
                    .split_whitespace()
                    .collect::<Vec<_>>()
                    .join(" "),
                v.trim(),
            ),
            None => {
                // A continuation of a list of time values or file numbers.
                if section == Section::Time && list != List::None {
                    let set = sets
                        .last_mut()
                        .ok_or_else(|| err(ln, "numbers before any 'time set:'".into()))?;
                    for t in line.split_whitespace() {
                        push_number(set_list(&mut set.times, &mut set.numbers, list), t, ln, path, max_steps)?;
                    }
                    continue;
                }
                if section == Section::Other {
                    continue;
                }
                return Err(err(ln, format!("expected 'key: value', found '{}'", clip(line))));
            }
        };
        list = List::None;
        match section {
            Section::Format => {
                if key == "type" {
                    let t = value
                        .to_ascii_lowercase()
                        .split_whitespace()
                        .collect::<Vec<_>>()
                        .join(" ");
                    if t == "ensight gold" {
                        format_ok = true;
                    } else if t == "ensight" {
                        return Err(InputError::Unsupported {
                            path: path.into(),
                            place: Place::Line(ln),
                            message: "this is an EnSight 6 case (type: ensight); sightline reads EnSight Gold: export as EnSight Gold".into(),
                        });
                    } else {
                        return Err(err(
                            ln,
                            format!("unknown format type '{}' (expected 'ensight gold')", clip(value)),
                        ));
                    }
                }
            }
            Section::Geometry => {
                if key == "model" {
                    let mut words: Vec<&str> = value.split_whitespace().collect();
                    let mut cco = false;
                    if let Some(p) = words.iter().position(|w| w.eq_ignore_ascii_case("change_coords_only")) {
                        cco = true;
                        words.truncate(p);
                    }
                    let spec =
                        file_spec(&words, ln).ok_or_else(|| err(ln, "expected 'model: [ts] [fs] file'".into()))?;
                    geometry = Some((spec, cco));
                } else {
                    ignored.push(format!("geometry '{key}' (line {ln}) is not used"));
                }
            }
            Section::Variable => {
                let words: Vec<&str> = value.split_whitespace().collect();
                if key.starts_with("constant per case") {
                    let name = words.iter().find(|w| w.parse::<f64>().is_err()).copied().unwrap_or("?");
                    variables.push(Variable {
                        kind: key.clone(),
                        name: name.to_string(),
                        file: None,
                    });
                    continue;
                }
                // Complex variables: desc real_file imag_file frequency; others: desc file.
                let complex = key.starts_with("complex");
                let words_for_spec: Vec<&str> = if complex && words.len() >= 4 {
                    words[..words.len() - 2].to_vec()
                } else {
                    words.clone()
                };
                let spec = file_spec(&words_for_spec, ln)
                    .ok_or_else(|| err(ln, format!("expected '{key}: [ts] [fs] name file'")))?;
                let name = if words_for_spec.len() >= 2 {
                    words_for_spec[words_for_spec.len() - 2].to_string()
                } else {
                    return Err(err(ln, format!("expected '{key}: [ts] [fs] name file'")));
                };
                variables.push(Variable {
                    kind: key.clone(),
                    name,
                    file: Some(spec),
                });
            }
            Section::Time => match key.as_str() {
                "time set" => {
                    let id = first_int(value).ok_or_else(|| err(ln, "expected 'time set: N'".into()))?;
                    sets.push(RawSet {
                        id,
                        steps: None,
                        start: 0,
                        incr: 1,
                        numbers: Vec::new(),
                        times: Vec::new(),
                        line: ln,
                    });
                }
                "number of steps" | "filename start number" | "filename increment" => {
                    let set = sets
                        .last_mut()
                        .ok_or_else(|| err(ln, format!("'{key}' before any 'time set:'")))?;
                    let v = first_int(value).ok_or_else(|| err(ln, format!("'{key}': expected an integer")))?;
                    match key.as_str() {
                        "number of steps" => {
                            if v < 0 || v as u64 > max_steps {
                                return Err(InputError::Limit {
                                    path: path.into(),
                                    place: Place::Line(ln),
                                    message: format!("the case claims {v} time steps"),
                                    limit: max_steps,
                                });
                            }
                            set.steps = Some(v as u64);
                        }
                        "filename start number" => set.start = v,
                        _ => set.incr = v,
                    }
                }
                "time values" | "filename numbers" => {
                    let set = sets
                        .last_mut()
                        .ok_or_else(|| err(ln, format!("'{key}' before any 'time set:'")))?;
                    list = if key == "time values" {
                        List::Times
                    } else {
                        List::Numbers
                    };
                    for t in value.split_whitespace() {
                        push_number(set_list(&mut set.times, &mut set.numbers, list), t, ln, path, max_steps)?;
                    }
                }
                "time values file" | "filename numbers file" => {
                    return Err(InputError::Unsupported {
                        path: path.into(),
                        place: Place::Line(ln),
                        message: format!("'{key}:' (values in a separate file); list them in the case file"),
                    })
                }
                _ => ignored.push(format!("time entry '{key}' (line {ln}) is not used")),
            },
            Section::File => match key.as_str() {
                "file set" => {
                    let id = first_int(value).ok_or_else(|| err(ln, "expected 'file set: N'".into()))?;
                    file_sets.push(FileSet { id, files: Vec::new() });
                    pending_index = None;
                }
                "filename index" => {
                    pending_index =
                        Some(first_int(value).ok_or_else(|| err(ln, "expected 'filename index: N'".into()))?);
                }
                "number of steps" => {
                    let fs = file_sets
                        .last_mut()
                        .ok_or_else(|| err(ln, "'number of steps' before any 'file set:'".into()))?;
                    let v = first_int(value).ok_or_else(|| err(ln, "expected 'number of steps: N'".into()))?;
                    if v < 0 || v as u64 > max_steps {
                        return Err(InputError::Limit {
                            path: path.into(),
                            place: Place::Line(ln),
                            message: format!("the case claims {v} steps in a file set"),
                            limit: max_steps,
                        });
                    }
                    fs.files.push((pending_index.take(), v as usize));
                }
                _ => ignored.push(format!("file entry '{key}' (line {ln}) is not used")),
            },
            Section::None => {
                return Err(err(
                    ln,
                    format!("'{}' before the FORMAT section: not an EnSight case file", clip(line)),
                ))
            }
            Section::Other => {}
        }
    }
    if !format_ok {
        return Err(InputError::malformed(
            path,
            Place::File,
            "no 'type: ensight gold' in a FORMAT section: not an EnSight Gold case file",
        ));
    }
    let (geometry, change_coords_only) = geometry.ok_or_else(|| {
        InputError::malformed(
            path,
            Place::File,
            "no 'model:' line in a GEOMETRY section: the case names no geometry file",
        )
    })?;
    let mut time_sets = Vec::new();
    for s in sets {
        let steps = match s.steps {
            Some(n) => n as usize,
            None => s.times.len(),
        };
        if s.times.len() < steps {
            return Err(err(
                s.line,
                format!("time set {}: {steps} steps but {} time values", s.id, s.times.len()),
            ));
        }
        let times: Vec<f64> = s.times[..steps].to_vec();
        if times
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(err(s.line, format!("time set {}: the time values must increase", s.id)));
        }
        let numbers = if s.numbers.is_empty() {
            (0..steps as i64)
                .map(|k| s.start.saturating_add(k.saturating_mul(s.incr)))
                .collect()
        } else if s.numbers.len() < steps {
            return Err(err(
                s.line,
                format!("time set {}: {steps} steps but {} file numbers", s.id, s.numbers.len()),
            ));
        } else {
            s.numbers[..steps].to_vec()
        };
        time_sets.push(TimeSet {
            id: s.id,
            times,
            numbers,
        });
    }
    Ok(CaseFile {
        path: path.to_path_buf(),
        geometry,
        change_coords_only,
        variables,
        time_sets,
        file_sets,
        ignored,
    })
}

fn set_list<'a>(times: &'a mut Vec<f64>, numbers: &'a mut Vec<i64>, list: List) -> NumList<'a> {
    match list {
        List::Numbers => NumList::Ints(numbers),
        _ => NumList::Floats(times),
    }
}

enum NumList<'a> {
    Floats(&'a mut Vec<f64>),
    Ints(&'a mut Vec<i64>),
}

fn push_number(list: NumList<'_>, t: &str, ln: usize, path: &Path, max: u64) -> Result<(), InputError> {
    let bad =
        |what: &str| InputError::malformed(path, Place::Line(ln), format!("expected {what}, found '{}'", clip(t)));
    let long = |n: usize| InputError::Limit {
        path: path.into(),
        place: Place::Line(ln),
        message: format!("more than {n} values in a time set"),
        limit: max,
    };
    match list {
        NumList::Floats(v) => {
            let x: f64 = t.parse().map_err(|_| bad("a time value"))?;
            if !x.is_finite() {
                return Err(bad("a finite time value"));
            }
            if v.len() as u64 >= max {
                return Err(long(v.len()));
            }
            v.push(x);
        }
        NumList::Ints(v) => {
            let x: i64 = t.parse().map_err(|_| bad("a file number"))?;
            if v.len() as u64 >= max {
                return Err(long(v.len()));
            }
            v.push(x);
        }
    }
    Ok(())
}

fn first_int(v: &str) -> Option<i64> {
    v.split_whitespace().next()?.parse().ok()
}

/// `[ts] [fs] [name] file`: leading integers are the time and file sets; the file is the last
/// word.
fn file_spec(words: &[&str], line: usize) -> Option<FileSpec> {
    let name = words.last()?.to_string();
    let ints: Vec<i64> = words[..words.len() - 1]
        .iter()
        .map_while(|w| w.parse::<i64>().ok())
        .take(2)
        .collect();
    Some(FileSpec {
        ts: ints.first().copied(),
        fs: ints.get(1).copied(),
        name,
        line,
    })
}

fn clip(t: &str) -> String {
    t.chars().take(60).collect()
}

/// `name` with its first run of `*` replaced by `n`, zero-padded to the run's length.
pub fn expand(name: &str, n: i64) -> String {
    let Some(s) = name.find('*') else {
        return name.to_string();
    };
    let len = name[s..].chars().take_while(|&c| c == '*').count();
    let digits = if n < 0 {
        format!("-{:0w$}", -n, w = len.saturating_sub(1))
    } else {
        format!("{n:0len$}")
    };
    format!("{}{}{}", &name[..s], digits, &name[s + len..])
}

impl CaseFile {
    /// The folder the case's files are relative to.
    pub fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    /// A time set by number.
    pub fn time_set(&self, id: i64) -> Option<&TimeSet> {
        self.time_sets.iter().find(|t| t.id == id)
    }

    /// The files and times of an entry's steps; `None` times for a static entry (one step).
    pub fn steps(&self, spec: &FileSpec) -> Result<(Vec<StepFile>, Option<Vec<f64>>), InputError> {
        let err = |m: String| InputError::malformed(&self.path, Place::Line(spec.line), m);
        let ts = match spec.ts {
            Some(id) => Some(
                self.time_set(id)
                    .ok_or_else(|| err(format!("time set {id} is not defined in the TIME section")))?,
            ),
            None if spec.name.contains('*') => match self.time_sets.as_slice() {
                [only] => Some(only),
                _ => return Err(err(format!("'{}' has wildcards but names no time set", spec.name))),
            },
            None => None,
        };
        let Some(ts) = ts else {
            if spec.fs.is_some() {
                return Err(err("a file set without a time set".into()));
            }
            return Ok((
                vec![StepFile {
                    path: self.dir().join(&spec.name),
                    block: None,
                }],
                None,
            ));
        };
        let mut files = Vec::with_capacity(ts.times.len());
        if let Some(fs_id) = spec.fs {
            let fs = self
                .file_sets
                .iter()
                .find(|f| f.id == fs_id)
                .ok_or_else(|| err(format!("file set {fs_id} is not defined in the FILE section")))?;
            for &(index, n) in &fs.files {
                let name = match index {
                    Some(i) => expand(&spec.name, i),
                    None => spec.name.clone(),
                };
                for b in 0..n {
                    if files.len() < ts.times.len() {
                        files.push(StepFile {
                            path: self.dir().join(&name),
                            block: Some(b),
                        });
                    }
                }
            }
            if files.len() != ts.times.len() {
                return Err(err(format!(
                    "file set {fs_id} holds {} steps but time set {} has {}",
                    fs.files.iter().map(|f| f.1).sum::<usize>(),
                    ts.id,
                    ts.times.len()
                )));
            }
        } else {
            for &n in &ts.numbers {
                files.push(StepFile {
                    path: self.dir().join(expand(&spec.name, n)),
                    block: None,
                });
            }
        }
        Ok((files, Some(ts.times.clone())))
    }
}
