//! Gulf Coast Data Concepts' X16 accelerometer loggers (X16-1D, X16-5 and
//! their kin): comma-separated text, a header of `;Tag, value, ..` lines
//! (`;Title`, `;Version`, `;Start_time`, `;SampleRate`, `;Headers`, ..), then
//! `time,Ax,Ay,Az` rows of seconds since the header's start time and the
//! sensor's raw counts, and a last `;` line saying why the logger stopped.
//! The format is the one the makers' manuals give: "X16-1D USB Accelerometer
//! Data Logger User Manual", Gulf Coast Data Concepts, Rev B, 22 March 2016,
//! §3.2 "Data Format" (Table 2 and Figure 19, p. 17) and §3.3 "Data
//! Conversion" (p. 18); "X16-5 User Manual", Rev New, §3.3 (p. 18).
//!
//! A logger splits a long recording over several files (`DATA-001.CSV`,
//! `DATA-002.CSV`, ..), each with its own header and start time; their texts
//! one after the other (`cat DATA-*.CSV`) read as one recording, each part's
//! samples placed by its own start time.

use super::columns::Col;
use super::import::{ImportError, Unit};
use super::table::Table;

/// The counts per g of the models whose manuals give it, at the gain they
/// give it for: 16-bit data over the ±16 g range, 65,536 / 32 = 2,048
/// counts/g ("divide the raw data by 2048"; X16-1D manual Rev B p. 18,
/// X16-5 manual Rev New p. 18, both at low gain).
pub const KNOWN_SCALES: &[(&str, f64)] = &[("x16-1d", 2048.0), ("x16-5", 2048.0)];

/// Whether `text` is an X16 file: its first line is the `;Title` tag.
pub(super) fn is_x16(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .is_some_and(|l| l.to_ascii_lowercase().starts_with(";title"))
}

/// An X16 recording as a table of elapsed seconds (on the first part's
/// clock) and raw counts, with the counts per g it is read at.
pub(super) struct X16 {
    pub table: Table,
    pub counts_per_g: f64,
}

/// One header tag: its line and its comma-separated values after the name.
struct Tag<'a> {
    line: usize,
    values: Vec<&'a str>,
}

/// The parts of `text` (each from a `;Title` line), with their header tags
/// and data lines.
struct Part<'a> {
    tags: Vec<(String, Tag<'a>)>,
    rows: Vec<(usize, Vec<String>)>,
}

impl<'a> Part<'a> {
    fn tag(&self, name: &str) -> Option<&Tag<'a>> {
        self.tags.iter().find(|(n, _)| n == name).map(|(_, t)| t)
    }
}

fn parts(text: &str) -> Vec<Part<'_>> {
    let mut out: Vec<Part<'_>> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim_end_matches('\r').trim();
        if l.is_empty() {
            continue;
        }
        if let Some(tag) = l.strip_prefix(';') {
            let mut fields = tag.split(',').map(str::trim);
            let name = fields.next().unwrap_or("").to_ascii_lowercase();
            if name == "title" {
                out.push(Part {
                    tags: Vec::new(),
                    rows: Vec::new(),
                });
            }
            // Any other `;` line (the logger's last, why it stopped) is a
            // comment.
            if let Some(p) = out.last_mut() {
                p.tags.push((
                    name,
                    Tag {
                        line,
                        values: fields.collect(),
                    },
                ));
            }
            continue;
        }
        if let Some(p) = out.last_mut() {
            p.rows
                .push((line, l.split(',').map(|f| f.trim().to_string()).collect()));
        }
    }
    out
}

/// Reads an X16 file (or several parts of one recording, one after the
/// other). `counts_per_g` is the user's, for a model or gain whose scale
/// [`KNOWN_SCALES`] does not hold.
pub(super) fn read(text: &str, counts_per_g: Option<f64>) -> Result<X16, ImportError> {
    let parts = parts(text);
    let Some(first) = parts.first() else {
        return Err(ImportError::whole(
            "an X16 file starts with its ;Title line",
        ));
    };
    let counts_per_g = scale(first, counts_per_g)?;
    let names = header_names(first)?;
    let rows = joined_rows(&parts, &names)?;
    Ok(X16 {
        table: Table {
            header: (first.tag("headers").map_or(1, |t| t.line), names),
            rows,
            decimal_comma: false,
        },
        counts_per_g,
    })
}

/// The counts per g: the user's, else the known scale of the model the
/// first part's title names at low gain; an error on the title line where
/// neither is there.
fn scale(first: &Part<'_>, counts_per_g: Option<f64>) -> Result<f64, ImportError> {
    let title = first.tag("title").map_or((1, String::new()), |t| {
        (t.line, t.values.join(",").to_ascii_lowercase())
    });
    // The model is the title's value that names it (`X16-1D`).
    let model = title
        .1
        .split(',')
        .map(str::trim)
        .find(|v| v.starts_with('x'))
        .unwrap_or("unknown")
        .to_string();
    let gain = first
        .tag("gain")
        .and_then(|t| t.values.first())
        .map(|g| g.to_ascii_lowercase());
    let known = KNOWN_SCALES
        .iter()
        .find(|(m, _)| *m == model)
        .map(|(_, s)| *s)
        .filter(|_| gain.as_deref().is_none_or(|g| g == "low"));
    match counts_per_g.or(known) {
        Some(c) => Ok(c),
        None => {
            let what = match &gain {
                Some(g) if g != "low" => format!("{model} at {g} gain"),
                _ => format!("the model {model}"),
            };
            Err(ImportError::at(
                title.0,
                Some("Title"),
                format!(
                    "the counts per g of {what} are not known here (the makers' manuals give \
                     2048 for the X16-1D and X16-5 at low gain); give counts_per_g \
                     (--counts-per-g)"
                ),
            ))
        }
    }
}

/// Every part's rows as one recording on the first part's clock (each
/// part's start time from the first's added to its elapsed times); parts
/// whose columns differ from `names`, or that start before the previous
/// one ended, are refused at their line.
fn joined_rows(
    parts: &[Part<'_>],
    names: &[String],
) -> Result<Vec<(usize, Vec<String>)>, ImportError> {
    let Some(first) = parts.first() else {
        return Ok(Vec::new());
    };
    let origin = start_s(first)?;
    let mut rows: Vec<(usize, Vec<String>)> = Vec::new();
    let time_of = |fields: &[String]| fields.first().and_then(|t| t.parse::<f64>().ok());
    for (k, part) in parts.iter().enumerate() {
        if k > 0 && header_names(part)? != names {
            let line = part.tag("headers").map_or(0, |t| t.line);
            return Err(ImportError::at(
                line,
                Some("Headers"),
                "the columns differ from the first part's: the parts are not of one recording",
            ));
        }
        let offset = start_s(part)? - origin;
        let previous_end = rows.last().and_then(|(_, f)| time_of(f));
        for (i, (line, mut fields)) in part.rows.iter().cloned().enumerate() {
            if offset != 0.0
                && let Some(t) = fields.first_mut()
                && let Ok(elapsed) = t.parse::<f64>()
            {
                *t = format!("{}", offset + elapsed);
            }
            if i == 0
                && let (Some(prev), Some(t)) = (previous_end, time_of(&fields))
                && t <= prev
            {
                return Err(ImportError::at(
                    line,
                    Some("time"),
                    format!(
                        "this part starts at {t} s on the first part's clock, before the \
                         previous part ended ({prev} s): the parts overlap or are out of order"
                    ),
                ));
            }
            rows.push((line, fields));
        }
    }
    Ok(rows)
}

/// The column names of a part's `;Headers` tag.
fn header_names(part: &Part<'_>) -> Result<Vec<String>, ImportError> {
    let title = part.tag("title").map_or(1, |t| t.line);
    let Some(h) = part.tag("headers") else {
        return Err(ImportError::at(
            title,
            None,
            "an X16 file's header names its columns in a ;Headers line (time,Ax,Ay,Az); \
             this part has none",
        ));
    };
    Ok(h.values.iter().map(|v| v.to_string()).collect())
}

/// The columns of an X16 header: the time, then the three accelerations
/// (raw counts); a gyroscope or magnetometer column is not read.
pub(super) fn columns(line: usize, names: &[String]) -> Result<Vec<Col>, ImportError> {
    let cols: Vec<Col> = names
        .iter()
        .enumerate()
        .map(|(i, n)| match (i, n.to_ascii_lowercase().as_str()) {
            (0, "time") => Col::Time,
            (_, "ax") => Col::Acc(0, Some(Unit::G)),
            (_, "ay") => Col::Acc(1, Some(Unit::G)),
            (_, "az") => Col::Acc(2, Some(Unit::G)),
            _ => Col::Ignored,
        })
        .collect();
    for (want, name) in [(Col::Time, "time"), (Col::Acc(0, Some(Unit::G)), "Ax")]
        .into_iter()
        .chain([
            (Col::Acc(1, Some(Unit::G)), "Ay"),
            (Col::Acc(2, Some(Unit::G)), "Az"),
        ])
    {
        if !cols.contains(&want) {
            return Err(ImportError::at(
                line,
                Some("Headers"),
                format!("no {name} column; an X16 file's columns are time,Ax,Ay,Az"),
            ));
        }
    }
    Ok(cols)
}

/// A part's `;Start_time, YYYY-MM-DD, hh:mm:ss.sss` in seconds since
/// 1970-01-01 (the logger's clock, no time zone).
fn start_s(part: &Part<'_>) -> Result<f64, ImportError> {
    let title = part.tag("title").map_or(1, |t| t.line);
    let Some(tag) = part.tag("start_time") else {
        return Err(ImportError::at(
            title,
            None,
            "an X16 file's header gives its start in a ;Start_time line; this part has none",
        ));
    };
    let bad = || {
        ImportError::at(
            tag.line,
            Some("Start_time"),
            format!(
                "\"{}\" is not a start time of the form 2016-01-04, 10:25:14.000",
                tag.values.join(", ")
            ),
        )
    };
    let (Some(date), Some(time)) = (tag.values.first(), tag.values.get(1)) else {
        return Err(bad());
    };
    let d: Vec<i64> = date.split('-').map_while(|x| x.parse().ok()).collect();
    let t: Vec<f64> = time.split(':').map_while(|x| x.parse().ok()).collect();
    let ([y, m, day], [h, min, s]) = (d.as_slice(), t.as_slice()) else {
        return Err(bad());
    };
    if !(1..=12).contains(m) || !(1..=31).contains(day) || !(0.0..60.0).contains(s) {
        return Err(bad());
    }
    Ok(crate::time::days_from_civil(*y, *m, *day) as f64 * 86_400.0 + h * 3600.0 + min * 60.0 + s)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PART_1: &str = ";Title, http://www.gcdataconcepts.com, X16-1D, ADXL345
;Version, 1110, Build date, Dec 30 2015, SN:CCDC4016131F31B
;Start_time, 2016-01-04, 10:25:14.000
;Temperature, -999.00, deg C, Vbat, 1444, mv
;SampleRate, 100,Hz
;Deadband, 0, counts
;DeadbandTimeout, 0,sec
;Headers, time,Ax,Ay,Az
0.003,799,650,-1773
0.013,805,661,-1808
";

    #[test]
    fn the_manuals_example_reads_with_its_scale_and_parts_join_on_their_start_times() {
        assert!(is_x16(PART_1));
        let x = read(PART_1, None).expect("reads");
        assert_eq!(x.counts_per_g, 2048.0);
        assert_eq!(x.table.header.1, ["time", "Ax", "Ay", "Az"]);
        assert_eq!(
            x.table.rows[0],
            (
                9,
                vec!["0.003".into(), "799".into(), "650".into(), "-1773".into()]
            )
        );
        // A second part one second later, its clock from 0 again.
        let part_2 = PART_1
            .replace("10:25:14.000", "10:25:15.000")
            .replace("0.003,799", "0.004,799");
        let both = read(&format!("{PART_1}{part_2}"), None).expect("reads");
        let times: Vec<&str> = both.table.rows.iter().map(|(_, f)| f[0].as_str()).collect();
        assert_eq!(times, ["0.003", "0.013", "1.004", "1.013"]);
        assert_eq!(
            both.table.rows[2].0, 19,
            "lines counted in the text as given"
        );
        // Out of order: the second part first.
        let e = read(&format!("{part_2}{PART_1}"), None)
            .err()
            .expect("refused");
        assert_eq!((e.line, e.column.as_deref()), (Some(19), Some("time")));
    }

    #[test]
    fn an_unknown_scale_or_a_damaged_header_is_refused_naming_line_and_tag() {
        let other = PART_1.replace("X16-1D", "X16-9");
        let e = read(&other, None).err().expect("refused");
        assert_eq!((e.line, e.column.as_deref()), (Some(1), Some("Title")));
        assert!(e.message.contains("counts_per_g"), "{e}");
        assert_eq!(
            read(&other, Some(1024.0)).map(|x| x.counts_per_g).ok(),
            Some(1024.0)
        );
        let high = PART_1.replace(";SampleRate", ";Gain, high\n;SampleRate");
        assert!(read(&high, None).is_err());
        let e = read(&PART_1.replace("10:25:14.000", "25 o'clock"), None)
            .err()
            .expect("refused");
        assert_eq!((e.line, e.column.as_deref()), (Some(3), Some("Start_time")));
        let e = columns(8, &["time".into(), "Ax".into(), "Ay".into()]).expect_err("refused");
        assert!(e.message.contains("Az"), "{e}");
    }

    /// The sample (one recording over two files, the logger turned a quarter
    /// turn) reads, as the files' texts one after the other, to the same
    /// series as its generic twin (the same counts over 2048, in the body
    /// frame), declared or detected axes alike.
    #[test]
    fn the_sample_reads_as_its_generic_twin() {
        use crate::measured::axes::AxisMap;
        use crate::measured::import::{ImportOptions, Layout, read};
        let x16 = [
            include_str!("../../examples/measured/family-short-x16/DATA-001.CSV"),
            include_str!("../../examples/measured/family-short-x16/DATA-002.CSV"),
        ]
        .concat();
        let twin = read(
            include_str!("../../examples/measured/family-short-x16-twin.csv"),
            &ImportOptions::default(),
        )
        .expect("the twin reads");
        let declared = AxisMap::parse("x=-y,y=x,z=z").expect("axes");
        for axes in [Some(declared), None] {
            let opts = ImportOptions {
                axes,
                ..Default::default()
            };
            let run = read(&x16, &opts).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(run.layout, Layout::X16);
            assert_eq!(run.axes, declared, "{:?}", run.warnings);
            assert_eq!(
                (run.rows, run.len(), run.rate_hz),
                (twin.rows, twin.len(), twin.rate_hz)
            );
            assert_eq!(run.t0_s, twin.t0_s);
            let worst = run
                .acc_g
                .iter()
                .zip(&twin.acc_g)
                .flat_map(|(a, b)| (0..3).map(move |k| (a[k] - b[k]).abs()))
                .fold(0.0, f64::max);
            assert!(worst < 1e-6, "worst difference {worst} g");
        }
    }
}
