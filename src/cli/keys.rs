//! `slidecheck keys create | list | revoke`: the service's API keys
//! (docs/security.md). Works while `serve` runs on the same `--data`
//! directory or `--database`; a change takes effect at the service's next
//! request.

use super::Invalid;
use clap::{Args, Subcommand};
use slidecheck::service::keys::{KeyBook, KeyRow, Role};
use slidecheck::service::store::StoreLocation;
use slidecheck::service::store::sqlite::SQLITE_FILE;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args)]
pub struct KeysArgs {
    #[command(subcommand)]
    command: KeysCommand,
    /// The service's data directory (as `serve --data`).
    #[arg(
        long,
        global = true,
        env = "SLIDECHECK_DATA",
        default_value = "./slidecheck-data",
        value_name = "DIR"
    )]
    data: PathBuf,
    /// The services' PostgreSQL database (as `serve --database`), instead
    /// of --data.
    #[arg(
        long,
        global = true,
        env = "DATABASE_URL",
        value_name = "URL",
        hide_env_values = true
    )]
    database: Option<String>,
    /// Make a new store in --data when it holds none (without it a
    /// directory with no store is refused: a mistyped path would otherwise
    /// make an empty store that no service reads).
    #[arg(long, global = true)]
    create: bool,
}

#[derive(Subcommand)]
enum KeysCommand {
    /// Create a key and print it, once: only its hash is stored. Creating
    /// the first key turns keys mode on: every /api/v1 route but defaults
    /// and examples then needs a key.
    Create {
        /// Who the key is for (shown by `keys list`).
        #[arg(long, value_name = "NAME")]
        name: String,
        /// An admin key: reads and cancels every job, not only its own.
        #[arg(long)]
        admin: bool,
    },
    /// List the keys (id, role, created, revoked, name); never their secrets.
    List,
    /// Revoke a key by its id: refused (401) from the next request on.
    Revoke {
        /// The key's id (the part after `sck_`, as `keys list` shows it).
        id: String,
    },
}

/// Milliseconds since the epoch as `YYYY-MM-DDTHH:MM:SSZ`.
fn utc(ms: i64) -> String {
    slidecheck::time::rfc3339(ms.div_euclid(1000))
}

fn line(k: &KeyRow) -> String {
    let revoked = k.revoked_unix_ms.map_or_else(|| "-".to_string(), utc);
    format!(
        "{}\t{}\t{}\t{}\t{}",
        k.id,
        k.role.as_str(),
        utc(k.created_unix_ms),
        revoked,
        k.name
    )
}

pub fn keys(a: &KeysArgs) -> Result<ExitCode, Invalid> {
    let fail = |e: slidecheck::service::keys::KeyError| Invalid(e.to_string());
    let at = StoreLocation::new(a.database.as_deref(), &a.data);
    if let StoreLocation::Dir(dir) = &at
        && !a.create
        && !dir.join(SQLITE_FILE).is_file()
    {
        return Err(Invalid(format!(
            "--data {}: no slidecheck store there (no {SQLITE_FILE}); check the path, \
             or give --create to make a new store in it",
            dir.display()
        )));
    }
    let book = KeyBook::open_at(&at).map_err(fail)?;
    match &a.command {
        KeysCommand::Create { name, admin } => {
            let role = if *admin { Role::Admin } else { Role::Client };
            let (row, key) = book.create(name, role).map_err(fail)?;
            println!("{key}");
            eprintln!(
                "created {} key {} ({}); it is shown only now: keep it, it cannot be read back",
                row.role.as_str(),
                row.id,
                row.name
            );
        }
        KeysCommand::List => {
            println!("id\trole\tcreated\trevoked\tname");
            for k in book.list().map_err(fail)? {
                println!("{}", line(&k));
            }
        }
        KeysCommand::Revoke { id } => {
            let k = book.revoke(id).map_err(fail)?;
            println!("{}", line(&k));
        }
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_dates() {
        assert_eq!(super::utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(super::utc(951_782_400_000), "2000-02-29T00:00:00Z");
        assert_eq!(super::utc(1_797_379_199_000), "2026-12-15T23:59:59Z");
    }
}
