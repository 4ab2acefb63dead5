//! Per-client API keys: `sck_<id>_<secret>`, 256 random bits of secret from
//! the operating system, of which only the SHA-256 is stored.
//!
//! Why SHA-256 and not a password hash (argon2, bcrypt): those are slow on
//! purpose so that a stolen table of *low-entropy* passwords cannot be
//! guessed offline; a 256-bit random secret cannot be guessed at any speed,
//! so a fast hash loses nothing and keeps checking a key on every request
//! cheap (about a microsecond). The id in the key finds its row; the hashes
//! are then compared in constant time.
//!
//! Keys live in the service's own database (table `keys`, migration 0004 on
//! SQLite, 0001 on PostgreSQL). `slidecheck keys` runs while `serve` may
//! hold the data directory's lock: it opens the database without that lock
//! ([`Store::open_unlocked`]), which is safe because the lock only keeps two
//! *services* from running the same queue; SQLite (WAL, a busy timeout) lets
//! two processes write, and PostgreSQL any number. The service reads the
//! table on each request, so a key created or revoked takes effect at once,
//! with no restart.

use super::store::{Store, StoreError, StoreLocation, now_unix_ms};

/// What a key may do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Submits jobs and reads and cancels its own only.
    Client,
    /// Reads and cancels every job.
    Admin,
}

impl Role {
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Client => "client",
            Role::Admin => "admin",
        }
    }

    pub(crate) fn parse(s: &str) -> Role {
        // The table's CHECK allows only these two; anything else is a client.
        if s == "admin" {
            Role::Admin
        } else {
            Role::Client
        }
    }
}

/// A stored key, without its hash.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRow {
    pub id: String,
    pub name: String,
    pub role: Role,
    pub created_unix_ms: i64,
    pub revoked_unix_ms: Option<i64>,
}

/// Why a presented key is refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Not a key of this service (malformed, unknown id, or wrong secret).
    Invalid,
    /// A key that was revoked.
    Revoked,
}

/// What can go wrong creating or revoking keys.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    #[error("{0}")]
    Store(#[from] StoreError),
    #[error("the operating system's random source failed: {0}")]
    Random(String),
    #[error("{0}")]
    Invalid(String),
}

/// The prefix of every key, so that a leaked one is easy to recognise (and
/// to search for in logs and repositories).
pub const PREFIX: &str = "sck_";
/// Bytes of the id (hex in the key) and of the secret.
const ID_BYTES: usize = 6;
const SECRET_BYTES: usize = 32;

fn random_hex(n: usize) -> Result<String, KeyError> {
    crate::hash::random_hex(n).map_err(|e| KeyError::Random(e.to_string()))
}

/// SHA-256 of the whole key, hex: what the table keeps.
pub fn hash(key: &str) -> String {
    crate::hash::sha256_hex(key.as_bytes())
}

/// The id inside `sck_<id>_<secret>`, when `key` has that shape.
pub fn id_in(key: &str) -> Option<&str> {
    let (id, secret) = key.strip_prefix(PREFIX)?.split_once('_')?;
    let hexy = |s: &str, n: usize| s.len() == 2 * n && s.bytes().all(|b| b.is_ascii_hexdigit());
    (hexy(id, ID_BYTES) && hexy(secret, SECRET_BYTES)).then_some(id)
}

/// Whether `presented` is the key `found` (the row of its id and the hash
/// stored for it), and live.
pub fn verify(found: Option<(KeyRow, String)>, presented: &str) -> Result<KeyRow, Refusal> {
    match found {
        Some((row, stored)) if super::auth::constant_time_eq(&hash(presented), &stored) => {
            if row.revoked_unix_ms.is_some() {
                Err(Refusal::Revoked)
            } else {
                Ok(row)
            }
        }
        _ => Err(Refusal::Invalid),
    }
}

/// The keys of a data directory or database, for `slidecheck keys` (works
/// while services run on the same one).
pub struct KeyBook {
    store: Store,
}

/// Longest key name, in characters.
pub const MAX_NAME_CHARS: usize = 100;

impl KeyBook {
    /// Opens (creating if needed) the database of the data directory `dir`.
    pub fn open(dir: &std::path::Path) -> Result<KeyBook, KeyError> {
        KeyBook::open_at(&StoreLocation::Dir(dir.to_path_buf()))
    }

    /// Opens the database at `at` (a data directory or a PostgreSQL URL).
    pub fn open_at(at: &StoreLocation) -> Result<KeyBook, KeyError> {
        Ok(KeyBook {
            store: Store::open_unlocked(at)?,
        })
    }

    /// Creates a key; returns its row and the key itself, which is shown
    /// once and stored only as its hash.
    pub fn create(&self, name: &str, role: Role) -> Result<(KeyRow, String), KeyError> {
        let name = name.trim();
        if name.is_empty() || name.chars().count() > MAX_NAME_CHARS {
            return Err(KeyError::Invalid(format!(
                "--name must be 1 to {MAX_NAME_CHARS} characters, got {}",
                name.chars().count()
            )));
        }
        if name.chars().any(char::is_control) {
            return Err(KeyError::Invalid(
                "--name must not hold control characters".into(),
            ));
        }
        let id = random_hex(ID_BYTES)?;
        let key = format!("{PREFIX}{id}_{}", random_hex(SECRET_BYTES)?);
        let row = KeyRow {
            id,
            name: name.to_string(),
            role,
            created_unix_ms: now_unix_ms(),
            revoked_unix_ms: None,
        };
        self.store.insert_key(&row, &hash(&key))?;
        Ok((row, key))
    }

    /// Every key, oldest first.
    pub fn list(&self) -> Result<Vec<KeyRow>, KeyError> {
        Ok(self.store.keys()?)
    }

    /// Revokes key `id`; its row as it now is (an already revoked key keeps
    /// its first revocation time).
    pub fn revoke(&self, id: &str) -> Result<KeyRow, KeyError> {
        self.store
            .revoke_key(id, now_unix_ms())?
            .ok_or_else(|| KeyError::Invalid(format!("there is no key with id {id}")))
    }

    /// True once any key was created.
    pub fn any(&self) -> Result<bool, KeyError> {
        Ok(self.store.has_keys()?)
    }

    /// The live key `presented`, or why it is refused.
    pub fn verify(&self, presented: &str) -> Result<Result<KeyRow, Refusal>, KeyError> {
        Ok(self.store.verify_key(presented)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_have_one_shape() {
        let k = format!("sck_{}_{}", "ab12".repeat(3), "0f".repeat(32));
        assert_eq!(id_in(&k), Some("ab12ab12ab12"));
        assert_eq!(id_in("sck_ab12ab12ab12_short"), None);
        assert_eq!(id_in(&k.replace("sck_", "xyz_")), None);
        assert_eq!(id_in("s3cret"), None);
        assert_eq!(hash(&k).len(), 64);
    }

    #[test]
    fn create_verify_revoke() -> Result<(), KeyError> {
        let dir = tempfile::tempdir().map_err(|e| KeyError::Invalid(e.to_string()))?;
        let book = KeyBook::open(dir.path())?;
        assert!(!book.any()?);
        let (row, key) = book.create("ci", Role::Client)?;
        assert!(book.any()?);
        assert_eq!(id_in(&key), Some(row.id.as_str()));
        assert_eq!(book.verify(&key)?, Ok(row.clone()));
        let forged = format!("{}{}", &key[..key.len() - 1], "x");
        assert_eq!(book.verify(&forged)?, Err(Refusal::Invalid));
        let last = if key.ends_with('0') { '1' } else { '0' };
        let wrong = format!("{}{last}", &key[..key.len() - 1]);
        assert_eq!(book.verify(&wrong)?, Err(Refusal::Invalid));
        let revoked = book.revoke(&row.id)?;
        assert!(revoked.revoked_unix_ms.is_some());
        assert_eq!(book.verify(&key)?, Err(Refusal::Revoked));
        assert!(book.revoke("nope").is_err());
        assert!(book.create(" ", Role::Admin).is_err());
        Ok(())
    }
}
