//! `slidecheck keys create | list | revoke` through the real binary, on
//! their own and beside a running `slidecheck serve` on the same data
//! directory (docs/security.md).

use crate::serve::Served;
use crate::support::{assert_refused, scratch, slidecheck, text};

fn keys(args: &[&str], data: &str) -> std::process::Output {
    slidecheck(&[&["keys"], args, &["--data", data]].concat())
}

#[test]
fn keys_are_created_listed_and_revoked_without_showing_secrets() {
    let data = scratch("keys-cli-data");
    let _ = std::fs::remove_dir_all(&data);
    let made = keys(&["create", "--name", "ci pipeline", "--create"], &data);
    assert_eq!(made.status.code(), Some(0), "{}", text(&made.stderr));
    let key = text(&made.stdout).trim().to_string();
    assert!(
        key.starts_with("sck_") && key.len() == 4 + 12 + 1 + 64,
        "{key}"
    );
    assert!(text(&made.stderr).contains("shown only now"));
    let id = key[4..16].to_string();
    let admin = keys(&["create", "--name", "ops", "--admin"], &data);
    assert_eq!(admin.status.code(), Some(0));

    let list = text(&keys(&["list"], &data).stdout);
    let lines: Vec<&str> = list.lines().collect();
    assert_eq!(lines.len(), 3, "{list}");
    assert!(
        lines[1].starts_with(&format!("{id}\tclient\t")) && lines[1].ends_with("\t-\tci pipeline"),
        "{list}"
    );
    assert!(lines[2].contains("\tadmin\t"), "{list}");
    assert!(!list.contains(&key[17..]), "a secret in the list");

    let revoked = keys(&["revoke", &id], &data);
    assert_eq!(revoked.status.code(), Some(0));
    assert!(
        !text(&revoked.stdout).contains("\t-\t"),
        "{}",
        text(&revoked.stdout)
    );

    assert_refused(&keys(&["revoke", "nope"], &data), "no key with id nope");
    assert_refused(
        &keys(&["create", "--name", " "], &data),
        "--name must be 1 to 100",
    );
    assert_eq!(slidecheck(&["keys", "create"]).status.code(), Some(2));
}

/// A mistyped `--data` is refused, naming the flag and the path, instead of
/// a new empty store made there (whose keys no service would read); with
/// `--create` the store is made.
#[test]
fn keys_refuse_a_directory_with_no_store_unless_asked_to_create_one() {
    let data = scratch("keys-no-store");
    let _ = std::fs::remove_dir_all(&data);
    for args in [&["list"][..], &["create", "--name", "ci"][..]] {
        let out = keys(args, &data);
        assert_refused(&out, &format!("--data {data}: no slidecheck store there"));
        assert!(
            text(&out.stderr).contains("--create"),
            "{}",
            text(&out.stderr)
        );
        assert!(
            !std::path::Path::new(&data)
                .join("slidecheck.sqlite3")
                .exists(),
            "{args:?} made a store"
        );
    }
    // An existing directory with no store in it is refused the same way.
    std::fs::create_dir_all(&data).unwrap_or_else(|e| panic!("{e}"));
    assert_refused(&keys(&["list"], &data), "no slidecheck store there");
    let made = keys(&["create", "--name", "ci", "--create"], &data);
    assert_eq!(made.status.code(), Some(0), "{}", text(&made.stderr));
    let list = keys(&["list"], &data);
    assert_eq!(list.status.code(), Some(0), "{}", text(&list.stderr));
    assert_eq!(
        text(&list.stdout).lines().count(),
        2,
        "{}",
        text(&list.stdout)
    );
}

/// `keys` works while `serve` holds the directory's lock, and the service
/// follows at once: the first key closes the API, a revoked key is refused.
#[test]
fn keys_change_a_running_service_at_once() {
    let data = scratch("keys-serve-data");
    let _ = std::fs::remove_dir_all(&data);
    let served = Served::start(
        &["--addr", "127.0.0.1:0", "--data", &data],
        env!("CARGO_MANIFEST_DIR"),
        &[],
    );
    let list = "/api/v1/simulations";
    assert!(
        served.get(list).starts_with("HTTP/1.1 200"),
        "open before any key"
    );
    let made = keys(&["create", "--name", "ci"], &data);
    assert_eq!(made.status.code(), Some(0), "{}", text(&made.stderr));
    let key = text(&made.stdout).trim().to_string();
    assert!(served.get(list).starts_with("HTTP/1.1 401"));
    assert!(served.get_as(list, Some(&key)).starts_with("HTTP/1.1 200"));
    assert!(served.get("/api/v1/defaults").starts_with("HTTP/1.1 200"));
    assert_eq!(keys(&["revoke", &key[4..16]], &data).status.code(), Some(0));
    let refused = served.get_as(list, Some(&key));
    assert!(
        refused.starts_with("HTTP/1.1 401") && refused.contains("revoked"),
        "{refused}"
    );
}

/// On a non-loopback address the log says what is open: everything with no
/// token and no key, the reads with only the token; nothing with a key.
#[test]
fn serve_warns_in_its_log_what_a_network_address_leaves_open() {
    use std::io::BufRead;
    let log_of = |data: &str, env: &[(&str, &str)]| {
        let mut child = crate::support::command(&["serve", "--addr", "0.0.0.0:0", "--data", data])
            .envs(env.iter().copied())
            .env("SLIDECHECK_LOG_FORMAT", "text")
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("serve starts");
        let mut log = String::new();
        let stderr = std::io::BufReader::new(child.stderr.take().expect("stderr"));
        for line in stderr.lines().map_while(Result::ok) {
            log.push_str(&line);
            log.push('\n');
            if line.contains("listening") {
                break;
            }
        }
        let _ = child.kill();
        let _ = child.wait();
        log
    };
    let data = scratch("keys-warn-data");
    let _ = std::fs::remove_dir_all(&data);
    assert!(log_of(&data, &[]).contains("open mode on a non-loopback address"));
    let token = log_of(&data, &[("SLIDECHECK_API_TOKEN", "t")]);
    assert!(token.contains("guards writes only"), "{token}");
    assert_eq!(
        keys(&["create", "--name", "ci"], &data).status.code(),
        Some(0)
    );
    let keyed = log_of(&data, &[]);
    assert!(!keyed.contains("WARN"), "{keyed}");
}
