//! The command line: `simulate`, `check`, `compare` and `serve`. Option flags become the
//! same `{"design", "options"}` request that HTTP takes, read by the same
//! field reader, so the command line and the service validate (and answer)
//! alike; this module holds what the commands share: reading files and
//! standard input, the request, and messages naming the flag at fault.

/// `slidecheck check`.
pub mod check;
/// `slidecheck compare`: measured runs against the design.
pub mod compare;
/// `slidecheck diff`: what changed between two revisions.
pub mod diff;
/// The one flag table of `simulate` and `check`.
pub mod flags;
/// `slidecheck healthcheck`.
pub mod healthcheck;
/// `slidecheck keys`: create, list and revoke API keys.
pub mod keys;
/// `slidecheck man`: a manual page per command.
pub mod man;
/// `slidecheck serve`.
pub mod serve;
/// `slidecheck simulate`.
pub mod simulate;

use flags::Given;
use serde::Serialize;
use serde_json::{Map, Value, json};
use slidecheck::input::InputError;
use slidecheck::service::config::DEFAULT_MAX_BODY_BYTES;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Lets a closed standard output end the process as it ends other Unix
/// tools (`slidecheck completions bash | head`): by SIGPIPE, silently.
/// Rust ignores SIGPIPE, so a write to a closed pipe fails and `print!`
/// panics. Not for `serve` or `healthcheck`, which write to sockets and
/// must see a peer's close as an error, not die of it.
pub fn die_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition at start, before
    // any thread exists, races with nothing.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// A user-facing failure: message for stderr, exit code 2 (invalid input).
#[derive(Debug)]
pub struct Invalid(pub String);

/// The most bytes any input file (or standard input) is read to, as the
/// API's body limit: `--max-input-bytes` sets it for the run.
static INPUT_LIMIT: AtomicUsize = AtomicUsize::new(DEFAULT_MAX_BODY_BYTES);

/// Sets the input limit for this run (`--max-input-bytes`).
pub fn set_input_limit(bytes: usize) {
    INPUT_LIMIT.store(bytes, Ordering::Relaxed);
}

/// The text of a file, or of standard input for `-`, read to the input
/// limit and no further: a larger input (or an endless one, `/dev/zero`) is
/// refused once the limit is passed.
pub fn read_text(path: &Path) -> Result<String, Invalid> {
    let limit = INPUT_LIMIT.load(Ordering::Relaxed);
    let shown = if path == Path::new("-") {
        "standard input".to_string()
    } else {
        path.display().to_string()
    };
    let mut bytes = Vec::new();
    let read = if path == Path::new("-") {
        std::io::Read::read_to_end(
            &mut std::io::Read::take(std::io::stdin(), limit as u64 + 1),
            &mut bytes,
        )
    } else {
        std::fs::File::open(path).and_then(|f| {
            std::io::Read::read_to_end(&mut std::io::Read::take(f, limit as u64 + 1), &mut bytes)
        })
    };
    read.map_err(|e| Invalid(format!("cannot read {shown}: {e}")))?;
    if bytes.len() > limit {
        return Err(Invalid(format!(
            "{shown} is larger than {limit} bytes, the input limit (the API's body limit); \
             --max-input-bytes raises it"
        )));
    }
    String::from_utf8(bytes).map_err(|e| {
        Invalid(format!(
            "cannot read {shown}: not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

/// The flags that give a CSV centreline's design fields, each with the field
/// it sets (one of `geometry::csv::DESIGN_FIELDS`).
const CSV_FLAGS: [(&str, &str); 7] = [
    ("name", "name"),
    ("tube-radius", "tube_radius_m"),
    ("open-angle", "open_angle_deg"),
    ("water-flow", "water_flow_lps"),
    ("smoothing", "smoothing_m"),
    ("units", "units"),
    ("up-axis", "up_axis"),
];

/// What both commands read: the design file and the options.
#[derive(clap::Args, Clone)]
pub struct Common {
    /// The design: a JSON file, a CAD centreline CSV (x,y,z per line), or `-`
    /// for standard input. CSV when `--format csv`, the file ends in `.csv`,
    /// or the text does not start with `{`.
    pub design: PathBuf,
    /// Read the design as `json` or `csv` [default: by extension, else by content].
    #[arg(long, value_name = "FORMAT", value_parser = ["json", "csv"])]
    pub format: Option<String>,
    /// CSV only: the design's name [default: the file's stem, `CAD centreline` for `-`].
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// CSV only: the design's tube radius (m) [default: 0.5].
    #[arg(long, value_name = "M")]
    pub tube_radius: Option<String>,
    /// CSV only: the design's open angle (degrees; 180 is a closed tube) [default: 180].
    #[arg(long, value_name = "DEG")]
    pub open_angle: Option<String>,
    /// CSV only: the design's water flow (L/s).
    #[arg(long, value_name = "LPS")]
    pub water_flow: Option<String>,
    /// CSV only: the axis passes within M of every point [default: the
    /// coordinates' rounding step where it could bend the curve, else 0].
    #[arg(long, value_name = "M")]
    pub smoothing: Option<String>,
    /// CSV only: the unit of the coordinates: m, mm or ft [default: m].
    #[arg(long, value_name = "UNIT")]
    pub units: Option<String>,
    /// CSV only: which coordinate is up: z or y [default: z].
    #[arg(long, value_name = "AXIS")]
    pub up_axis: Option<String>,
    /// A JSON options object, as the HTTP API takes it; flags override it.
    #[arg(long, value_name = "FILE")]
    pub options: Option<PathBuf>,
    /// Indent the JSON.
    #[arg(long)]
    pub pretty: bool,
    /// Read no input file (or standard input) past this many bytes (the
    /// API's body limit by default).
    #[arg(long, value_name = "BYTES", default_value_t = DEFAULT_MAX_BODY_BYTES)]
    pub max_input_bytes: usize,
}

impl Common {
    /// The CSV design flags given, as (flag, design field, value).
    fn csv_flags(&self) -> Vec<(&'static str, &'static str, &str)> {
        let values = [
            &self.name,
            &self.tube_radius,
            &self.open_angle,
            &self.water_flow,
            &self.smoothing,
            &self.units,
            &self.up_axis,
        ];
        CSV_FLAGS
            .iter()
            .zip(values)
            .filter_map(|((flag, field), v)| v.as_deref().map(|v| (*flag, *field, v)))
            .collect()
    }

    /// Whether `text` (of the design file) is a CSV centreline.
    fn is_csv(&self, text: &str) -> bool {
        match self.format.as_deref() {
            Some(f) => f == "csv",
            None => {
                self.design
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
                    || !text.trim_start().starts_with('{')
            }
        }
    }

    /// The design document, not yet validated (a CSV centreline is read by
    /// the one CSV reader with the CSV flags, errors naming its lines), and
    /// the SHA-256 of its bytes as read (the file, or standard input).
    pub fn design_hashed(&self) -> Result<(Value, String), Invalid> {
        let text = read_text(&self.design)?;
        let sha256 = slidecheck::hash::sha256_hex(text.as_bytes());
        self.design_from_text(&text).map(|d| (d, sha256))
    }

    fn design_from_text(&self, text: &str) -> Result<Value, Invalid> {
        let shown = self.design.display();
        let flags = self.csv_flags();
        if !self.is_csv(text) {
            if let Some((flag, field, _)) = flags.first() {
                return Err(Invalid(format!(
                    "--{flag} is for a CSV design; the JSON design {shown} carries its own {field}"
                )));
            }
            return serde_json::from_str(text)
                .map_err(|e| Invalid(format!("invalid design {shown}:\n  not valid JSON: {e}")));
        }
        let stem = (self.design != Path::new("-"))
            .then(|| self.design.file_stem())
            .flatten()
            .map(|s| s.to_string_lossy().into_owned());
        let mut fields: Vec<(&str, &str)> = flags.iter().map(|(_, f, v)| (*f, *v)).collect();
        if let (None, Some(stem)) = (&self.name, &stem) {
            fields.push(("name", stem));
        }
        slidecheck::geometry::csv::read_design(text, &fields)
            .map(|(_, doc)| doc)
            .map_err(|e| {
                let lines: Vec<String> = e
                    .errors
                    .iter()
                    .map(|fe| match flags.iter().find(|(_, f, _)| *f == fe.field) {
                        Some((flag, ..)) => format!("  --{flag} ({}): {}", fe.field, fe.message),
                        None => format!("  {fe}"),
                    })
                    .collect();
                Invalid(format!("invalid design {shown}:\n{}", lines.join("\n")))
            })
    }

    /// The `--options` file's object, or an empty one.
    pub fn options_file(&self) -> Result<Map<String, Value>, Invalid> {
        let Some(p) = &self.options else {
            return Ok(Map::new());
        };
        match serde_json::from_str(&read_text(p)?) {
            Ok(Value::Object(m)) => Ok(m),
            Ok(_) => Err(Invalid(format!(
                "--options {}: must hold a JSON object",
                p.display()
            ))),
            Err(e) => Err(Invalid(format!(
                "--options {}: not valid JSON: {e}",
                p.display()
            ))),
        }
    }

    /// The request body `{"design": .., "options": ..}`.
    pub fn request(&self, options: Map<String, Value>) -> Result<Value, Invalid> {
        self.request_hashed(options).map(|(body, _)| body)
    }

    /// [`Common::request`] and the SHA-256 of the design as read.
    pub fn request_hashed(&self, options: Map<String, Value>) -> Result<(Value, String), Invalid> {
        let (design, sha256) = self.design_hashed()?;
        Ok((
            json!({"design": design, "options": Value::Object(options)}),
            sha256,
        ))
    }

    /// Every problem of a request, the design's under its file and the
    /// options' under the flag that sets each.
    pub fn errors(&self, flags: &Given, e: &InputError) -> Invalid {
        let mut d = Vec::new();
        let mut o = Vec::new();
        for fe in &e.errors {
            if let Some(f) = fe
                .field
                .strip_prefix("design.")
                .or((fe.field == "design").then_some(""))
            {
                d.push(if f.is_empty() {
                    format!("  {}", fe.message)
                } else {
                    format!("  {f}: {}", fe.message)
                });
            } else {
                let f = fe.field.strip_prefix("options.").unwrap_or(&fe.field);
                o.push(format!(
                    "  {} ({}): {}",
                    flags.flag_of(f),
                    fe.field,
                    fe.message
                ));
            }
        }
        let mut parts = Vec::new();
        if !d.is_empty() {
            parts.push(format!(
                "invalid design {}:\n{}",
                self.design.display(),
                d.join("\n")
            ));
        }
        if !o.is_empty() {
            parts.push(format!("invalid options:\n{}", o.join("\n")));
        }
        Invalid(parts.join("\n"))
    }
}

/// `value` as JSON on standard output, indented if asked.
pub fn print_json(value: &impl Serialize, pretty: bool) -> Result<(), Invalid> {
    let json = if pretty {
        serde_json::to_string_pretty(value)
    } else {
        serde_json::to_string(value)
    }
    .map_err(|e| Invalid(format!("cannot write the result: {e}")))?;
    println!("{json}");
    Ok(())
}

/// A subcommand's flags, added to its clap command only when that command
/// is parsed or shown ([`clap::Command::defer`]): a run builds the flags of
/// the one command it names, not those of all nine (about 0.4 M of the 0.6
/// M instructions clap spent building the whole tree at every start).
/// Help, completion scripts and manual pages build the whole tree as
/// before (`Command::build` runs every deferred part).
pub struct Lazy<T>(pub T);

/// What a deferred command adds after its flags (`diff` renames its design).
pub trait Deferred: clap::Args {
    fn after(cmd: clap::Command) -> clap::Command {
        cmd
    }
}

impl<T: Deferred> clap::FromArgMatches for Lazy<T> {
    fn from_arg_matches(m: &clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches(m).map(Lazy)
    }
    fn from_arg_matches_mut(m: &mut clap::ArgMatches) -> Result<Self, clap::Error> {
        T::from_arg_matches_mut(m).map(Lazy)
    }
    fn update_from_arg_matches(&mut self, m: &clap::ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches(m)
    }
    fn update_from_arg_matches_mut(&mut self, m: &mut clap::ArgMatches) -> Result<(), clap::Error> {
        self.0.update_from_arg_matches_mut(m)
    }
}

impl<T: Deferred> clap::Args for Lazy<T> {
    fn group_id() -> Option<clap::Id> {
        T::group_id()
    }
    fn augment_args(cmd: clap::Command) -> clap::Command {
        cmd.defer(|c| keep_about(c, |c| T::after(T::augment_args(c))))
    }
    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        cmd.defer(|c| keep_about(c, |c| T::after(T::augment_args_for_update(c))))
    }
}

/// `add(cmd)` with the about texts `cmd` had: the derive gives a command
/// its variant's doc comment after its flags, and the flags' struct's own
/// doc comment, which `augment_args` sets, must not replace it when the
/// flags come later.
fn keep_about(
    cmd: clap::Command,
    add: impl FnOnce(clap::Command) -> clap::Command,
) -> clap::Command {
    let about = cmd.get_about().cloned();
    let long_about = cmd.get_long_about().cloned();
    let cmd = add(cmd);
    let cmd = match about {
        Some(a) => cmd.about(a),
        None => cmd.about(None::<&str>),
    };
    match long_about {
        Some(a) => cmd.long_about(a),
        None => cmd.long_about(None::<&str>),
    }
}
