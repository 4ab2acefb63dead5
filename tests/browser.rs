//! The review page in a real headless Chromium, driven over WebDriver
//! (fantoccini, talking to Debian's chromedriver) against a real server on
//! port 0 serving `static/`. `.ci/run` installs `chromium` and `chromium-driver`
//! with apt when they are missing; without them this test fails and says so.
//!
//! Screenshots land in `tests/artifacts/` (kept out of git), at desktop
//! (1400x900), tablet and phone (390x844) widths.

use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use slidecheck::service::{Config, Running};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

#[path = "browser/measured.rs"]
mod measured;
#[path = "browser/print.rs"]
mod print;
#[path = "browser/users.rs"]
mod users;
#[path = "browser/views.rs"]
mod views;

const CHROMIUM: &str = "/usr/bin/chromium";
const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

struct Driver(Child);
impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn start_driver() -> (Driver, u16) {
    for p in [CHROMIUM, CHROMEDRIVER] {
        assert!(
            Path::new(p).exists(),
            "{p} is missing: install Debian's chromium and chromium-driver (`apt-get install -y chromium chromium-driver`; `bash .ci/run` does it)"
        );
    }
    // chromedriver picks its own port and says which: a port chosen here and
    // released before it binds could be taken by another test's driver.
    let mut child = Command::new(CHROMEDRIVER)
        .arg("--port=0")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("chromedriver starts");
    let stdout = child.stdout.take().expect("chromedriver's stdout");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        let mut tx = Some(tx);
        // Read to the end so that chromedriver never blocks on a full pipe.
        for line in std::io::BufReader::new(stdout)
            .lines()
            .map_while(Result::ok)
        {
            if let Some(rest) = line.split("started successfully on port ").nth(1) {
                let port = rest.trim_end_matches('.').trim().parse::<u16>().ok();
                if let (Some(tx), Some(port)) = (tx.take(), port) {
                    let _ = tx.send(port);
                }
            }
        }
    });
    let port = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("chromedriver says which port it listens on within 20 s");
    (Driver(child), port)
}

async fn browser(port: u16, profile: &Path, width: u32, height: u32) -> Client {
    let caps = json!({
        "goog:chromeOptions": {
            "binary": CHROMIUM,
            "args": [
                "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--disable-quic", "--no-first-run", "--disable-background-networking",
                "--disable-component-update", "--disable-sync",
                format!("--window-size={width},{height}"),
                format!("--user-data-dir={}", profile.display()),
            ]
        }
    });
    let caps = caps.as_object().cloned().expect("an object");
    ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{port}"))
        .await
        .expect("a WebDriver session")
}

/// The service on a free port with `data`, asking for `token` on the write
/// routes when given.
async fn server_with(data: &Path, token: Option<&str>) -> Running {
    let config = Config {
        addr: "127.0.0.1:0".into(),
        data_dir: data.to_path_buf(),
        static_dir: PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("static"),
        workers: 2,
        api_token: token.map(String::from),
        ..Config::default()
    };
    slidecheck::service::start(config)
        .await
        .expect("the service starts")
}

/// A Chrome DevTools command, sent through chromedriver's own endpoint
/// (`goog/cdp/execute`): what WebDriver itself cannot do.
#[derive(Debug)]
struct Cdp(&'static str, Value);

impl fantoccini::wd::WebDriverCompatibleCommand for Cdp {
    fn endpoint(
        &self,
        base: &url::Url,
        session: Option<&str>,
    ) -> Result<url::Url, url::ParseError> {
        base.join(&format!(
            "session/{}/goog/cdp/execute",
            session.unwrap_or_default()
        ))
    }

    fn method_and_body(&self, _: &url::Url) -> (axum::http::Method, Option<String>) {
        let body = json!({"cmd": self.0, "params": self.1});
        (axum::http::Method::POST, Some(body.to_string()))
    }
}

/// From the next page load on, the page's first request to each of `paths`
/// is answered `ms` later than it arrives: a slow network, made certain.
async fn delay_first_fetches(c: &Client, paths: &[&str], ms: u64) {
    let source = format!(
        "(() => {{ const slow = new Set({}); const f = window.fetch.bind(window);
          window.fetch = async (url, init) => {{
            const p = new URL(String(url), location.href).pathname;
            if (slow.delete(p)) await new Promise((r) => setTimeout(r, {ms}));
            return f(url, init);
          }}; }})();",
        json!(paths)
    );
    c.issue_cmd(Cdp(
        "Page.addScriptToEvaluateOnNewDocument",
        json!({"source": source}),
    ))
    .await
    .expect("the DevTools command runs");
}

/// How long a test waits for the page to show something before it gives up:
/// a wait ends as soon as it shows, so this only needs to be long enough for
/// a machine many times slower than this one (the service's workers run at
/// nice 10 and get a tenth of a core beside two busy loops).
const EVENTUALLY: Duration = Duration::from_secs(600);

/// Evaluates `expr` in the page until it is truthy (or panics after
/// `EVENTUALLY`).
async fn wait_js(c: &Client, expr: &str) -> Value {
    let t0 = Instant::now();
    loop {
        let v = c
            .execute(&format!("return ({expr});"), vec![])
            .await
            .expect("script runs");
        if !(v.is_null() || v == json!(false) || v == json!(0) || v == json!("")) {
            return v;
        }
        assert!(t0.elapsed() < EVENTUALLY, "timed out waiting for: {expr}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn js(c: &Client, body: &str) -> Value {
    c.execute(body, vec![]).await.expect("script runs")
}

/// `fetch` from inside the page (same origin), parsed as JSON.
async fn fetch_json(c: &Client, path: &str) -> Value {
    c.execute_async(
        "const [p, done] = arguments; fetch(p).then(r => r.json()).then(done, e => done({error: String(e)}));",
        vec![json!(path)],
    )
    .await
    .expect("fetch runs")
}

/// `POST` from inside the page with a body of `content_type`, parsed as JSON.
async fn post_from_page(c: &Client, path: &str, content_type: &str, body: &str) -> Value {
    c.execute_async(
        "const [p, t, b, done] = arguments; fetch(p, {method: 'POST', headers: {'Content-Type': t}, body: b}).then(r => r.json()).then(done, e => done({error: String(e)}));",
        vec![json!(path), json!(content_type), json!(body)],
    )
    .await
    .expect("fetch runs")
}

/// The page's widths: desktop and phone.
const DESKTOP: (u32, u32) = (1400, 900);
const PHONE: (u32, u32) = (390, 844);

/// Resizes the window, opens `url` (so that every view is drawn at that
/// width), waits for the verdict and checks that nothing is wider than the
/// window.
async fn open_at(c: &Client, (w, h): (u32, u32), url: &str) {
    c.set_window_size(w, h).await.expect("resize");
    c.goto("about:blank").await.expect("blank");
    c.goto(url).await.expect("the result's link");
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    let overflow = js(
        c,
        "return document.documentElement.scrollWidth - window.innerWidth;",
    )
    .await;
    let wide = js(c, "return [window.innerWidth, ...[...document.querySelectorAll('body *')].filter(e => e.getBoundingClientRect().right > window.innerWidth + 1).slice(0, 8).map(e => `${e.tagName}#${e.id}.${e.className && e.className.baseVal !== undefined ? e.className.baseVal : e.className} ${Math.round(e.getBoundingClientRect().right)}`)];").await;
    assert!(
        overflow.as_i64().unwrap_or(99) <= 1,
        "the page overflows {w} px by {overflow} px: {wide}"
    );
}

/// Waits until the page has read `/api/v1/defaults` (the rider presets are
/// in their picker).
async fn defaults_read(c: &Client) {
    wait_js(
        c,
        "document.querySelectorAll('#rider option').length >= 3 && document.getElementById('rider').value")
    .await;
}

/// The G chart's reference lines, each with its kind, value, height on the
/// chart, label, and the height the chart's own grid puts that value at.
async fn g_refs(c: &Client) -> Vec<Value> {
    let v = js(
        c,
        r#"const svg = document.querySelector('svg[data-chart=g]');
        const grid = [...svg.querySelectorAll('line.grid')].map(l => [+l.dataset.tick, +l.getAttribute('y1')]);
        const [[t0, y0], [t1, y1]] = [grid[0], grid[grid.length - 1]];
        return [...svg.querySelectorAll('line[data-ref]')].map(l => {
          const value = +l.getAttribute('data-ref');
          const label = svg.querySelector(`text[data-ref-label="${l.dataset.refKind}"]`);
          return {kind: l.dataset.refKind, value, y: +l.getAttribute('y1'),
                  grid_y: y0 + (value - t0) * (y1 - y0) / (t1 - t0),
                  label: label ? label.textContent : null};
        });"#,
    )
    .await;
    serde_json::from_value(v).expect("reference lines")
}

/// Whether any two labels of the G chart's reference lines overlap.
async fn ref_labels_overlap(c: &Client) -> bool {
    js(
        c,
        r#"const b = [...document.querySelectorAll('svg[data-chart=g] text.ref-label')].map(t => t.getBBox());
        return b.some((p, i) => b.some((q, j) => j > i && p.x < q.x + q.width && q.x < p.x + p.width && p.y < q.y + q.height && q.y < p.y + p.height));"#,
    )
    .await
        == json!(true)
}

/// Asserts that the G chart draws exactly `want` (kind, value) as reference
/// lines, each where the chart's grid puts its value, labelled with its
/// value, without overlapping labels.
async fn assert_g_refs(c: &Client, want: &[(&str, f64)]) -> Vec<Value> {
    let refs = g_refs(c).await;
    let got: Vec<(String, f64)> = refs
        .iter()
        .map(|r| {
            (
                r["kind"].as_str().unwrap_or("").to_string(),
                r["value"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect();
    let want_owned: Vec<(String, f64)> = want.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    assert_eq!(got, want_owned, "{refs:?}");
    for r in &refs {
        let (y, grid_y) = (
            r["y"].as_f64().unwrap_or(f64::NAN),
            r["grid_y"].as_f64().unwrap_or(f64::NAN),
        );
        assert!(
            (y - grid_y).abs() < 0.5,
            "line at {y}, grid says {grid_y}: {r}"
        );
        let value = r["value"].as_f64().unwrap_or(f64::NAN);
        assert!(
            r["label"]
                .as_str()
                .is_some_and(|l| l.starts_with(&format!("{value} g "))),
            "{r}"
        );
    }
    assert!(
        !ref_labels_overlap(c).await,
        "reference labels overlap: {refs:?}"
    );
    refs
}

fn artifacts() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/artifacts");
    std::fs::create_dir_all(&d).expect("artifacts dir");
    d
}

/// A screenshot of the whole page: the window is made tall enough for it,
/// then put back.
async fn screenshot(c: &Client, name: &str) {
    let (w, h) = c.get_window_size().await.expect("window size");
    let full = js(
        c,
        "window.scrollTo(0, 0); return document.documentElement.scrollHeight;",
    )
    .await;
    let full_h = full.as_u64().unwrap_or(h).clamp(h, 6000) as u32;
    c.set_window_size(w as u32, full_h + 120)
        .await
        .expect("resize");
    tokio::time::sleep(Duration::from_millis(300)).await;
    let png = c.screenshot().await.expect("a screenshot");
    c.set_window_size(w as u32, h as u32)
        .await
        .expect("resize back");
    assert!(
        png.len() > 10_000,
        "screenshot {name} is suspiciously small"
    );
    std::fs::write(artifacts().join(name), png).expect("screenshot written");
}

async fn verdict(c: &Client) -> Value {
    js(
        c,
        "return document.getElementById('verdict').dataset.verdict;",
    )
    .await
}

async fn no_page_errors(c: &Client) {
    let errs = js(c, "return window.slidecheckErrors;").await;
    assert_eq!(errs, json!([]), "the page logged errors");
}

/// Picks an example and waits for its geometry preview.
async fn pick_example(c: &Client, name: &str) {
    select_example(c, name).await;
    wait_js(
        c,
        "document.querySelectorAll('#top-view .axis-layer line').length > 20",
    )
    .await;
}

/// Chooses an example in the picker once the examples are listed (the
/// preview may still be on its way, or wait for a key).
async fn select_example(c: &Client, name: &str) {
    wait_js(
        c,
        &format!(
            "[...document.querySelectorAll('#example option')].some(o => o.value === '{name}')"
        ),
    )
    .await;
    c.find(Locator::Css("#example"))
        .await
        .expect("picker")
        .select_by_value(name)
        .await
        .expect("select");
}

/// Picks an example, waits for its geometry preview, runs it, waits for the
/// verdict; returns the simulation id.
async fn run_example(c: &Client, name: &str) -> String {
    pick_example(c, name).await;
    run_and_wait(c, "#run")
        .await
        .strip_prefix("simulations/")
        .expect("a simulation link")
        .to_string()
}

async fn check_result_views(c: &Client, id: &str) {
    let api = fetch_json(c, &format!("/api/v1/simulations/{id}")).await;
    // The axis coloured by G: many segments, several colours.
    let colours = js(c, "return new Set([...document.querySelectorAll('#top-view .axis-layer line')].map(l => l.getAttribute('stroke'))).size;").await;
    assert!(
        colours.as_u64().unwrap_or(0) >= 3,
        "top view has {colours} colours"
    );
    let side = js(
        c,
        "return document.querySelectorAll('#side-view .axis-layer line').length;",
    )
    .await;
    assert!(side.as_u64().unwrap_or(0) > 20);
    assert!(
        js(
            c,
            "return !!document.querySelector('#top-view path.trajectory');"
        )
        .await
            == json!(true)
    );
    // The charts: G raw and filtered with the limits the ride was judged
    // by (the result's rule set), speed, rotations.
    let g_paths = js(c, "return [...document.querySelectorAll('svg[data-chart=g] path.series-line')].filter(p => p.getAttribute('d').length > 100).length;").await;
    assert_eq!(g_paths, json!(2));
    let rs = &api["result"]["rule_set"];
    let limit = |k: &str| rs[k].as_f64().unwrap_or_else(|| panic!("{k} in {rs}"));
    assert_g_refs(
        c,
        &[
            ("g_safe", limit("g_safe_g")),
            ("g_never", limit("g_never_g")),
        ],
    )
    .await;
    let tick = js(c, "const t = document.querySelector('#legend text[data-tick=g_never]'); return t && +t.dataset.g;").await;
    assert_eq!(tick.as_f64(), Some(limit("g_never_g")));
    for chart in ["speed", "rotation"] {
        assert!(js(c, &format!("return document.querySelectorAll('svg[data-chart={chart}] path.series-line').length;")).await.as_u64().unwrap_or(0) >= 1);
    }
    // The 3D view drew something: non-background pixels in the canvas.
    let drawn = js(c, "const cv = document.getElementById('view3d'); const d = cv.getContext('2d').getImageData(0, 0, cv.width, cv.height).data; let n = 0; for (let i = 3; i < d.length; i += 4 * 97) if (d[i] > 0) n++; return n;").await;
    assert!(
        drawn.as_u64().unwrap_or(0) > 0,
        "3D view is empty ({drawn})"
    );
    // The zone rows are the API's danger zones, in order.
    let want: Vec<(String, String)> = api["result"]["danger_zones"]
        .as_array()
        .expect("zones")
        .iter()
        .map(|z| {
            (
                z["kind"].as_str().unwrap_or("").to_string(),
                z["severity"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    let rows = js(c, "return [...document.querySelectorAll('#zones tr[data-zone-kind]')].map(r => [r.dataset.zoneKind, r.dataset.zoneSeverity]);").await;
    let got: Vec<(String, String)> = serde_json::from_value(rows).expect("rows");
    assert_eq!(got, want);
    let verdict = js(
        c,
        "return document.getElementById('verdict').dataset.verdict;",
    )
    .await;
    let pass = api["result"]["verdict"]["pass"]
        .as_bool()
        .expect("a verdict");
    assert_eq!(verdict, json!(if pass { "pass" } else { "fail" }));
}

/// A server, a browser on its page, and what they need kept alive.
struct Session {
    c: Client,
    base: String,
    srv: Running,
    data: tempfile::TempDir,
    _profile: tempfile::TempDir,
    _driver: Driver,
}

async fn session() -> Session {
    session_with(None).await
}

/// [`session`] with a service that asks for `token`.
async fn session_with(token: Option<&str>) -> Session {
    let (driver, port) = start_driver();
    let data = tempfile::tempdir().expect("temp dir");
    let profile = tempfile::tempdir().expect("temp dir");
    let srv = server_with(data.path(), token).await;
    let base = format!("http://{}", srv.addr);
    let c = browser(port, profile.path(), DESKTOP.0, DESKTOP.1).await;
    c.goto(&format!("{base}/")).await.expect("page loads");
    Session {
        c,
        base,
        srv,
        data,
        _profile: profile,
        _driver: driver,
    }
}

impl Session {
    async fn end(self) {
        self.c.close().await.expect("session closed");
        self.srv.shutdown().await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn review_page_from_example_to_verdict_and_back() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());

    // A failing example: verdict, views, charts, zones.
    let id = run_example(c, "speed-slide").await;
    assert_eq!(verdict(c).await, json!("fail"));
    check_result_views(c, &id).await;
    assert!(
        js(c, "return document.querySelector('#verdict').textContent;")
            .await
            .as_str()
            .unwrap_or("")
            .contains("g_limit")
    );

    // Clicking a zone highlights its stretch in the axis views and the charts.
    c.find(Locator::Css("#zones tr[data-zone-kind=g_limit]"))
        .await
        .expect("a g_limit row")
        .click()
        .await
        .expect("click");
    wait_js(c, "document.querySelectorAll('#top-view .zone-highlight, #side-view .zone-highlight, svg[data-chart] .zone-highlight').length >= 5").await;
    // The same from the keyboard: Enter on a focused row toggles it.
    let row = c
        .find(Locator::Css("#zones tr[data-zone-kind=g_limit]"))
        .await
        .expect("row");
    row.send_keys("\u{E007}").await.expect("Enter");
    wait_js(
        c,
        "document.querySelectorAll('#top-view .zone-highlight').length === 0",
    )
    .await;

    // Hovering a chart moves the cursor on the axis views (and back).
    js(c, "const s = document.querySelector('svg[data-chart=speed]'); const r = s.getBoundingClientRect(); s.dispatchEvent(new PointerEvent('pointermove', {clientX: r.left + r.width * 0.5, clientY: r.top + r.height / 2, bubbles: true}));").await;
    wait_js(c, "document.querySelector('#top-view .cursor').getAttribute('visibility') === 'visible' && document.querySelector('#side-view .cursor').getAttribute('visibility') === 'visible'").await;
    js(c, "const s = document.getElementById('top-view'); const l = s.querySelectorAll('.axis-layer line')[10]; const r = l.getBoundingClientRect(); s.dispatchEvent(new PointerEvent('pointermove', {clientX: r.left + r.width / 2, clientY: r.top + r.height / 2, bubbles: true}));").await;
    wait_js(c, "document.querySelector('svg[data-chart=g] .cursor').getAttribute('visibility') === 'visible'").await;
    screenshot(c, "review-speed-slide.png").await;

    // The link opens the same result directly, in a fresh page.
    c.goto("about:blank").await.expect("blank");
    c.goto(&format!("{base}/#/simulations/{id}"))
        .await
        .expect("direct link");
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    check_result_views(c, &id).await;
    no_page_errors(c).await;

    // A passing example.
    let id2 = run_example(c, "family-tube").await;
    assert_eq!(verdict(c).await, json!("pass"));
    check_result_views(c, &id2).await;
    screenshot(c, "review-family-tube.png").await;

    // An invalid design: the API's error is shown next to the input, naming the field.
    js(c, r#"const t = document.getElementById('design-text'); t.value = JSON.stringify({elements: [{type: 'straight', length_m: 5}, {type: 'bend', bend_radius_m: 0.3, angle_deg: 90, turn_deg: 0}]}); t.dispatchEvent(new Event('input'));"#).await;
    wait_js(c, "document.getElementById('design-errors').textContent.includes('elements[1].bend_radius_m')").await;

    // Tablet width: nothing wider than the window. The verdict shown is the
    // family tube's until the link's result is in: wait for a new one.
    c.set_window_size(820, 1180).await.expect("resize");
    js(
        c,
        "document.getElementById('verdict').removeAttribute('data-verdict');",
    )
    .await;
    c.goto(&format!("{base}/#/simulations/{id}"))
        .await
        .expect("direct link");
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    let overflow = js(
        c,
        "return document.documentElement.scrollWidth - window.innerWidth;",
    )
    .await;
    assert!(
        overflow.as_i64().unwrap_or(99) <= 1,
        "page overflows the tablet width by {overflow} px"
    );
    // The error shown was about the design the result replaced.
    assert_eq!(
        js(
            c,
            "return document.getElementById('design-errors').textContent;"
        )
        .await,
        json!("")
    );
    screenshot(c, "review-tablet.png").await;
    no_page_errors(c).await;

    sess.end().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_sixty_second_ride_is_thinned_for_drawing() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    // A long gentle slope where friction nearly balances gravity: about a
    // minute at a little over 1 m/s (in the seed model: the full model's
    // water would carry the rider faster).
    let body = json!({
        "design": {"name": "slow", "friction": 0.08, "start": {"position_m": [0, 0, 10], "heading_deg": 0, "slope_deg": -4.85},
                    "elements": [{"type": "straight", "length_m": 100}]},
        "options": {"max_time_s": 120, "model": "seed"}
    });
    let job = c
        .execute_async(
            "const [b, done] = arguments; fetch('/api/v1/simulations?wait=600', {method: 'POST', headers: {'Content-Type': 'application/json'}, body: JSON.stringify(b)}).then(r => r.json()).then(done, e => done({error: String(e)}));",
            vec![body],
        )
        .await
        .expect("submitted");
    let id = job["id"].as_str().expect("an id").to_string();
    let ride_s = job["result"]["summary"]["ride_time_s"]
        .as_f64()
        .expect("done within the wait");
    assert!(ride_s > 55.0, "the ride took only {ride_s} s");
    c.goto(&format!("{base}/#/simulations/{id}"))
        .await
        .expect("direct link");
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    // Over 5,000 samples, at most ~1,500 kept per drawn line (thinning keeps
    // each bucket's first sample and its extremes).
    let points = js(c, "return Math.max(...[...document.querySelectorAll('svg[data-chart] path.series-line')].map(p => (p.getAttribute('d').match(/[ML]/g) || []).length));").await;
    let n = points.as_u64().expect("a count");
    assert!(n > 500 && n <= 2000, "a chart line has {n} points");
    no_page_errors(c).await;
    sess.end().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_acceptance_check_shows_on_the_page() {
    let sess = session().await;
    let c = &sess.c;
    pick_example(c, "speed-slide").await;
    click(c, "#run-check").await;
    wait_js(c, "document.getElementById('verdict').dataset.verdict && location.hash.startsWith('#/checks/')").await;
    assert_eq!(verdict(c).await, json!("fail"));
    let hash = js(c, "return location.hash;").await;
    let id = hash
        .as_str()
        .and_then(|h| h.strip_prefix("#/checks/"))
        .expect("a check link")
        .to_string();
    // The page's zones are the API's, and each names its governing case.
    let api = fetch_json(c, &format!("/api/v1/checks/{id}")).await;
    let want: Vec<String> = api["result"]["danger_zones"]
        .as_array()
        .expect("zones")
        .iter()
        .map(|z| z["kind"].as_str().unwrap_or("").to_string())
        .collect();
    let got: Vec<String> = serde_json::from_value(js(c, "return [...document.querySelectorAll('#zones tr[data-zone-kind]')].map(r => r.dataset.zoneKind);").await).expect("rows");
    assert_eq!(got, want);
    assert!(
        js(
            c,
            "return document.querySelector('#zones tbody').textContent;"
        )
        .await
        .as_str()
        .unwrap_or("")
        .contains("governing case")
    );
    // Coloured by the worst case, with the envelope charts and the report link.
    let colours = js(c, "return new Set([...document.querySelectorAll('#top-view .axis-layer line')].map(l => l.getAttribute('stroke'))).size;").await;
    assert!(colours.as_u64().unwrap_or(0) >= 3);
    assert!(
        js(
            c,
            "return document.querySelectorAll('svg[data-chart=g] path.series-line').length;"
        )
        .await
            == json!(1)
    );
    let report = js(
        c,
        "return document.querySelector('#check-links a').getAttribute('href');",
    )
    .await;
    assert_eq!(report, json!(format!("/api/v1/checks/{id}/report")));
    screenshot(c, "review-check-speed-slide.png").await;
    no_page_errors(c).await;
    sess.end().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_check_with_hints_shows_what_would_pass_and_a_new_run_clears_it() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    pick_example(c, "speed-slide").await;
    click(c, "#check-hints").await;
    let job = run_and_wait(c, "#run-check").await;
    let id = job.strip_prefix("checks/").expect("a check").to_string();
    let api = fetch_json(c, &format!("/api/v1/checks/{id}")).await;
    let items = api["result"]["hints"]["items"]
        .as_array()
        .cloned()
        .expect("the check was asked for hints");
    // One line per failing zone, the API's text, the bend named by its field.
    let lines = js(c, "return [document.getElementById('hints').hidden, [...document.querySelectorAll('#hints-list li')].map(li => [li.textContent, li.dataset.field || null])];").await;
    assert_eq!(lines[0], json!(false), "{lines}");
    let shown = lines[1].as_array().cloned().unwrap_or_default();
    assert_eq!(shown.len(), items.len(), "{lines}");
    for (row, item) in shown.iter().zip(&items) {
        assert_eq!(row[0], item["text"]);
        assert_eq!(row[1], item["field"]);
    }
    assert!(
        shown
            .iter()
            .any(|r| r[1] == json!("elements[3].bend_radius_m")),
        "{lines}"
    );
    // The report has the section too.
    let report = js(
        c,
        &format!("return fetch('/api/v1/checks/{id}/report').then(r => r.text());"),
    )
    .await;
    assert!(
        report.as_str().is_some_and(
            |t| t.contains("What would pass") && t.contains("elements[3].bend_radius_m")
        ),
        "no hints in the report"
    );
    screenshot(c, "check-hints-desktop.png").await;
    open_at(c, PHONE, &format!("{base}/#/checks/{id}")).await;
    wait_js(c, "!document.getElementById('hints').hidden").await;
    screenshot(c, "check-hints-phone.png").await;
    // The section alone, to read at phone width.
    let section = c
        .find(Locator::Css("#hints"))
        .await
        .expect("the hints")
        .screenshot()
        .await
        .expect("a screenshot of the hints");
    std::fs::write(artifacts().join("check-hints-phone-section.png"), section).expect("written");
    // A new run without hints leaves no hint of the old one on screen.
    c.set_window_size(DESKTOP.0, DESKTOP.1)
        .await
        .expect("resize");
    c.goto(&format!("{base}/")).await.expect("the page");
    pick_example(c, "family-short").await;
    run_and_wait(c, "#run").await;
    assert_eq!(
        js(c, "return [document.getElementById('hints').hidden, document.querySelectorAll('#hints-list li').length];").await,
        json!([true, 0])
    );
    no_page_errors(c).await;
    sess.end().await;
}

/// A CAD centreline: a quarter circle of radius 6 m falling 6.3 m, with a header.
fn centreline_csv() -> String {
    let mut text = String::from("x,y,z\n");
    for i in 0..80 {
        let a = i as f64 * 0.05;
        text.push_str(&format!(
            "{:.4},{:.4},{:.4}\n",
            6.0 * a.sin(),
            6.0 * (1.0 - a.cos()),
            12.0 - 0.08 * i as f64
        ));
    }
    text
}

/// Clicks the element `css` (a button, a checkbox).
async fn click(c: &Client, css: &str) {
    c.find(Locator::Css(css))
        .await
        .expect("the element")
        .click()
        .await
        .expect("click");
}

/// Writes `text` to `path` and uploads it as a CAD centreline CSV.
async fn upload_csv(c: &Client, path: &Path, text: &str) {
    std::fs::write(path, text).expect("csv written");
    c.find(Locator::Css("#csv-file"))
        .await
        .expect("csv input")
        .send_keys(path.to_str().expect("utf-8 path"))
        .await
        .expect("upload");
}

/// Clicks `button`, waits for a new verdict, and returns the job's path
/// from the link (`simulations/{id}` or `checks/{id}`).
async fn run_and_wait(c: &Client, button: &str) -> String {
    js(
        c,
        "document.getElementById('verdict').removeAttribute('data-verdict');",
    )
    .await;
    click(c, button).await;
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    let hash = js(c, "return location.hash;").await;
    hash.as_str()
        .and_then(|h| h.strip_prefix("#/"))
        .expect("a result link")
        .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_csv_centreline_is_read_by_the_service_and_run_as_read() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    defaults_read(c).await;
    let text = centreline_csv();
    // What the service reads from it, asked directly as a script would.
    let read = post_from_page(c, "/api/v1/geometry?name=centreline", "text/csv", &text).await;
    let want = read["design"].clone();
    assert!(
        want["points"].as_array().is_some_and(|p| p.len() == 80),
        "{read}"
    );
    let defaults = fetch_json(c, "/api/v1/defaults").await;

    // Uploaded: the page shows the design the service read, and its axis.
    upload_csv(c, &sess.data.path().join("centreline.csv"), &text).await;
    wait_js(c, "document.querySelectorAll('#top-view .axis-layer line').length > 20 && document.getElementById('design-text').value.includes('points')").await;
    let shown = js(c, "return document.getElementById('design-text').value;").await;
    let shown: Value = serde_json::from_str(shown.as_str().unwrap_or("")).expect("JSON shown");
    assert_eq!(shown, want);
    // The defaults the design leaves to the service, as the service names them.
    let info = js(
        c,
        "return document.getElementById('geometry-info').textContent;",
    )
    .await;
    let info = info.as_str().unwrap_or("");
    for part in [
        format!("tube radius {} m", defaults["design"]["tube_radius_m"]),
        format!("friction {}", defaults["design"]["friction"]),
        "80 points".to_string(),
        "read by the service".to_string(),
    ] {
        assert!(info.contains(&part), "{part:?} in {info:?}");
    }
    no_page_errors(c).await;

    // Run: the job's design is the service's reading.
    let job = run_and_wait(c, "#run").await;
    let id = job
        .strip_prefix("simulations/")
        .expect("a simulation")
        .to_string();
    assert_eq!(
        fetch_json(c, &format!("/api/v1/simulations/{id}/design")).await,
        want
    );
    check_result_views(c, &id).await;
    screenshot(c, "csv-upload-desktop.png").await;

    // Pasted: the text stays CSV; the preview and the run use the service's
    // reading (the default name: none was given).
    js(
        c,
        "document.querySelectorAll('#top-view .axis-layer line').forEach(l => l.remove());",
    )
    .await;
    js(c, &format!("const t = document.getElementById('design-text'); t.value = {}; t.dispatchEvent(new Event('input'));", json!(text))).await;
    wait_js(c, "document.querySelectorAll('#top-view .axis-layer line').length > 20 && document.getElementById('geometry-info').textContent.includes('CAD centreline')").await;
    let pasted = post_from_page(c, "/api/v1/geometry", "text/csv", &text).await["design"].clone();
    let job = run_and_wait(c, "#run-check").await;
    let check = job.strip_prefix("checks/").expect("a check").to_string();
    assert_eq!(
        fetch_json(c, &format!("/api/v1/checks/{check}/design")).await,
        pasted
    );
    assert!(
        js(
            c,
            "return document.getElementById('design-text').value.startsWith('x,y,z');"
        )
        .await
            == json!(true),
        "the pasted CSV was replaced"
    );

    // A bad line: the service's error names it.
    js(c, "const t = document.getElementById('design-text'); t.value = 'x,y,z\\n0,0,6\\n2,0,5.5\\n4,zero,5\\n6,0,4.5\\n'; t.dispatchEvent(new Event('input'));").await;
    wait_js(
        c,
        "document.getElementById('design-errors').textContent.includes('csv line 4')",
    )
    .await;
    no_page_errors(c).await;

    open_at(c, PHONE, &format!("{base}/#/simulations/{id}")).await;
    check_result_views(c, &id).await;
    screenshot(c, "csv-upload-phone.png").await;
    no_page_errors(c).await;
    sess.end().await;
}

/// Picks the rule set `id` on the page.
async fn choose_rule_set(c: &Client, id: &str) {
    choose(c, "#rule-set", id).await;
}

/// Picks `value` in the select `css`.
async fn choose(c: &Client, css: &str, value: &str) {
    c.find(Locator::Css(css))
        .await
        .expect("a select")
        .select_by_value(value)
        .await
        .expect("select");
}

/// A result judged by a body-axis set: no G lines, the chart and legend say
/// why, and the axis is coloured by the default set's limits `safe`, `never`.
async fn assert_astm_views(c: &Client, safe: f64, never: f64) {
    assert_g_refs(c, &[]).await;
    let note = js(c, "const n = document.querySelector('svg[data-chart=g]').closest('figure').querySelector('.chart-note'); return n && n.textContent;").await;
    assert!(
        note.as_str().is_some_and(|n| n.contains("body-axis")),
        "{note}"
    );
    let legend = js(c, "return [...document.querySelectorAll('#legend text[data-tick]')].map(t => +t.dataset.g).concat([document.querySelector('#legend').textContent]);").await;
    assert_eq!(legend[0].as_f64(), Some(safe));
    assert_eq!(legend[1].as_f64(), Some(never));
    let text = legend[2].as_str().unwrap_or("");
    assert!(
        text.contains("default rule set") && text.contains("body-axis"),
        "{text}"
    );
    let colours = js(c, "return new Set([...document.querySelectorAll('#top-view .axis-layer line')].map(l => l.getAttribute('stroke'))).size;").await;
    assert!(colours.as_u64().unwrap_or(0) >= 3, "{colours} colours");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_check_draws_the_limits_of_its_rule_set() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    defaults_read(c).await;
    let defaults = fetch_json(c, "/api/v1/defaults").await;
    let default_set = defaults["rule_sets"]
        .as_array()
        .and_then(|a| a.iter().find(|r| r["id"] == defaults["default_rule_set"]))
        .cloned()
        .expect("the default rule set");
    let safe = default_set["g_safe_g"].as_f64().expect("a safe limit");
    let never = default_set["g_never_g"]
        .as_f64()
        .expect("a never-exceed limit");

    // A limit override, submitted over HTTP, opened by its link.
    let design = fetch_json(c, "/api/v1/examples/family-short").await;
    let body = json!({"design": design, "options": {"riders": ["adult"], "friction": 0.08,
        "start_speed_mps": 1, "limits": {"g_never.limit_g": 4.5}}});
    let job = post_from_page(
        c,
        "/api/v1/checks?wait=600",
        "application/json",
        &body.to_string(),
    )
    .await;
    assert_eq!(job["status"], "done", "{job}");
    assert_eq!(job["result"]["rule_set"]["g_never_g"], 4.5);
    let id = job["id"].as_str().expect("an id").to_string();
    open_at(c, DESKTOP, &format!("{base}/#/checks/{id}")).await;
    let refs = assert_g_refs(c, &[("g_safe", safe), ("g_never", 4.5)]).await;
    let label = refs[1]["label"].as_str().unwrap_or("");
    assert!(label.contains(&format!("(was {never})")), "{label}");
    let legend = js(c, "return [document.querySelector('#legend text[data-tick=g_never]').dataset.g, document.querySelector('#legend').textContent];").await;
    assert_eq!(legend[0], json!("4.5"));
    assert!(
        legend[1]
            .as_str()
            .is_some_and(|t| t.contains(&format!("g_never.limit_g 4.5 (was {never})"))),
        "{legend}"
    );
    screenshot(c, "check-override-desktop.png").await;
    open_at(c, PHONE, &format!("{base}/#/checks/{id}")).await;
    assert_g_refs(c, &[("g_safe", safe), ("g_never", 4.5)]).await;
    screenshot(c, "check-override-phone.png").await;

    // A body-axis rule set, chosen on the page: no G lines, the chart and
    // legend say why, and the colours use the default set's limits.
    open_at(c, DESKTOP, &format!("{base}/#/checks/{id}")).await;
    pick_example(c, "family-short").await;
    choose_rule_set(c, "astm-f2291").await;
    let job = run_and_wait(c, "#run-check").await;
    let astm = job.strip_prefix("checks/").expect("a check").to_string();
    assert_ne!(astm, id);
    let api = fetch_json(c, &format!("/api/v1/checks/{astm}")).await;
    assert_eq!(api["result"]["rule_set"]["id"], "astm-f2291");
    assert_eq!(api["result"]["rule_set"]["g_never_g"], Value::Null);
    assert_astm_views(c, safe, never).await;
    screenshot(c, "check-astm-desktop.png").await;
    open_at(c, PHONE, &format!("{base}/#/checks/{astm}")).await;
    assert_astm_views(c, safe, never).await;
    screenshot(c, "check-astm-phone.png").await;

    // A single ride takes the rule set alike: chosen on the page ...
    open_at(c, DESKTOP, &format!("{base}/#/checks/{astm}")).await;
    pick_example(c, "family-short").await;
    choose_rule_set(c, "astm-f2291").await;
    let job = run_and_wait(c, "#run").await;
    let ride = job.strip_prefix("simulations/").expect("a simulation");
    let api = fetch_json(c, &format!("/api/v1/simulations/{ride}")).await;
    assert_eq!(api["result"]["rule_set"]["id"], "astm-f2291");
    assert_astm_views(c, safe, never).await;
    // ... or with a limit override, submitted over HTTP.
    let body = json!({"design": design, "options": {"limits": {"g_never.limit_g": 4.5}}});
    let job = post_from_page(
        c,
        "/api/v1/simulations?wait=600",
        "application/json",
        &body.to_string(),
    )
    .await;
    assert_eq!(job["result"]["rule_set"]["g_never_g"], 4.5, "{job}");
    let ride = job["id"].as_str().expect("an id").to_string();
    open_at(c, DESKTOP, &format!("{base}/#/simulations/{ride}")).await;
    assert_g_refs(c, &[("g_safe", safe), ("g_never", 4.5)]).await;
    screenshot(c, "ride-override-desktop.png").await;
    no_page_errors(c).await;
    sess.end().await;
}

async fn choose_model(c: &Client, model: &str) {
    choose(c, "#model", model).await;
}

/// The lines of the chart `id`, by name.
async fn chart_lines(c: &Client, id: &str) -> Vec<String> {
    serde_json::from_value(
        js(
            c,
            &format!("return [...document.querySelectorAll('svg[data-chart={id}] path.series-line')].map(p => p.dataset.series);"),
        )
        .await,
    )
    .expect("names")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_full_model_shows_the_water_and_the_energy_budget() {
    let sess = session().await;
    let c = &sess.c;
    wait_js(c, "document.getElementById('model').options.length === 2").await;
    assert_eq!(
        js(c, "return document.getElementById('model').value;").await,
        json!("full")
    );
    let id = run_example(c, "family-tube").await;
    // The speed chart carries the water's speed; the budget's five lines.
    assert_eq!(chart_lines(c, "speed").await, ["speed", "water"]);
    assert_eq!(
        chart_lines(c, "energy").await,
        ["released", "kinetic", "friction", "air", "water"]
    );
    let api = fetch_json(c, &format!("/api/v1/simulations/{id}")).await;
    let e = &api["result"]["summary"]["energy"];
    assert!(
        e["loss_friction_j"].as_f64().is_some_and(|x| x > 0.0),
        "{e}"
    );
    let tiles = js(c, "return document.getElementById('summary').textContent;").await;
    let tiles = tiles.as_str().unwrap_or("");
    assert!(
        tiles.contains("full") && tiles.contains("energy lost to"),
        "{tiles}"
    );
    screenshot(c, "review-full-model.png").await;
    c.set_window_size(PHONE.0, PHONE.1).await.expect("resize");
    js(
        c,
        "document.querySelector('svg[data-chart=energy]').scrollIntoView();",
    )
    .await;
    screenshot(c, "review-full-model-phone.png").await;
    c.set_window_size(DESKTOP.0, DESKTOP.1)
        .await
        .expect("resize");
    // The seed model: no water, no budget.
    choose_model(c, "seed").await;
    let seed = run_and_wait(c, "#run").await;
    let seed = seed
        .strip_prefix("simulations/")
        .expect("a link")
        .to_string();
    let api = fetch_json(c, &format!("/api/v1/simulations/{seed}")).await;
    assert_eq!(api["result"]["summary"]["model"], "seed");
    assert_eq!(chart_lines(c, "speed").await, ["speed"]);
    assert!(chart_lines(c, "energy").await.is_empty());
    // A check in the full model charts its representative case's budget.
    choose_model(c, "full").await;
    let check = run_and_wait(c, "#run-check").await;
    assert!(check.starts_with("checks/"), "{check}");
    assert_eq!(chart_lines(c, "water").await, ["water"]);
    assert_eq!(chart_lines(c, "energy").await.len(), 5);
    screenshot(c, "review-full-model-check.png").await;
    no_page_errors(c).await;
    sess.end().await;
}

/// A file that cannot be read after one that could: no verdict stays beside
/// it, and Run refuses until the design on screen can be read.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_verdict_never_shows_beside_a_design_that_failed() {
    let sess = session().await;
    let c = &sess.c;
    // A CSV centreline uploaded and run: its verdict shows.
    upload_csv(c, &sess.data.path().join("good.csv"), &centreline_csv()).await;
    wait_js(
        c,
        "document.getElementById('design-text').value.includes('points')",
    )
    .await;
    let first = run_and_wait(c, "#run").await;
    assert!(first.starts_with("simulations/"), "{first}");
    assert!(verdict(c).await.is_string());
    // A second file that fails to parse: its error, and no verdict.
    upload_csv(c, &sess.data.path().join("bad.csv"), "x,y,z\n0,0,1\n1,1\n").await;
    wait_js(
        c,
        "document.getElementById('design-errors').textContent.length > 0",
    )
    .await;
    assert_eq!(
        verdict(c).await,
        Value::Null,
        "no verdict beside the failed file"
    );
    assert_eq!(
        js(c, "return document.getElementById('summary').textContent;").await,
        json!("")
    );
    // Run refuses, saying why; no job is started.
    let hash = js(c, "return location.hash;").await;
    c.find(Locator::Css("#run"))
        .await
        .expect("run")
        .click()
        .await
        .expect("click");
    wait_js(
        c,
        "document.getElementById('run-errors').textContent.length > 0",
    )
    .await;
    let said = js(
        c,
        "return document.getElementById('run-errors').textContent;",
    )
    .await;
    assert!(
        said.as_str().unwrap_or("").contains("could not be read"),
        "{said}"
    );
    assert_eq!(js(c, "return location.hash;").await, hash);
    assert_eq!(verdict(c).await, Value::Null);
    screenshot(c, "review-failed-file.png").await;
    // A good design again: it runs.
    pick_example(c, "family-short").await;
    let again = run_and_wait(c, "#run").await;
    assert!(
        again.starts_with("simulations/") && again != first,
        "{again}"
    );
    no_page_errors(c).await;
    sess.end().await;
}

/// Types `secret` into the token box, as a user does.
async fn type_token(c: &Client, secret: &str) {
    let field = c.find(Locator::Css("#token")).await.expect("token field");
    field.send_keys(secret).await.expect("typed");
    js(
        c,
        "document.getElementById('token').dispatchEvent(new Event('change'));",
    )
    .await;
}

/// Once an API key exists even the preview needs one: the page asks for it
/// in the token box, previews and runs with it; it runs under the CSP, which
/// refuses (and the page records) an inline script.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_works_with_an_api_key_under_its_csp() {
    let sess = session().await;
    let c = &sess.c;
    let book = slidecheck::service::keys::KeyBook::open(sess.data.path()).expect("keys");
    let (_, key) = book
        .create("reviewer", slidecheck::service::keys::Role::Client)
        .expect("a key");
    c.goto(&format!("{}/", sess.base))
        .await
        .expect("page reloads");
    select_example(c, "family-short").await;
    wait_js(c, "!document.getElementById('token-box').hidden && document.getElementById('design-errors').textContent.includes('API token or key')").await;
    type_token(c, &key).await;
    wait_js(
        c,
        "document.querySelectorAll('#top-view .axis-layer line').length > 20",
    )
    .await;
    let link = run_and_wait(c, "#run").await;
    assert!(link.starts_with("simulations/"), "{link}");
    assert_eq!(verdict(c).await, json!("pass"));
    no_page_errors(c).await;
    js(c, "const s = document.createElement('script'); s.textContent = 'window.inlineRan = true'; document.head.appendChild(s);").await;
    wait_js(
        c,
        "window.slidecheckErrors.some(e => e.startsWith('CSP violation: script-src'))",
    )
    .await;
    assert_eq!(
        js(c, "return window.inlineRan === true;").await,
        json!(false)
    );
    sess.end().await;
}

/// A service that asks for a token: Run says so and shows a field for it;
/// with the token entered, the same Run goes through.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_page_asks_for_the_token_when_the_service_does() {
    let sess = session_with(Some("s3cret-token")).await;
    let c = &sess.c;
    // Hidden, and not drawn (a display rule must not override `hidden`).
    assert_eq!(
        js(c, "const b = document.getElementById('token-box'); return [b.hidden, b.getClientRects().length];").await,
        json!([true, 0])
    );
    pick_example(c, "family-short").await;
    c.find(Locator::Css("#run"))
        .await
        .expect("run")
        .click()
        .await
        .expect("click");
    wait_js(c, "!document.getElementById('token-box').hidden && document.getElementById('token-box').getClientRects().length > 0").await;
    let said = js(
        c,
        "return document.getElementById('run-errors').textContent;",
    )
    .await;
    assert!(said.as_str().unwrap_or("").contains("API token"), "{said}");
    assert_eq!(verdict(c).await, Value::Null);
    screenshot(c, "review-token.png").await;
    type_token(c, "s3cret-token").await;
    let link = run_and_wait(c, "#run").await;
    assert!(link.starts_with("simulations/"), "{link}");
    assert_eq!(verdict(c).await, json!("pass"));
    no_page_errors(c).await;
    sess.end().await;
}

/// The report's printable text box in CSS px (96 per inch): its `@page`
/// margins are 18 mm top and bottom, 14 mm left and right.
fn text_box_px(page_w_mm: f64, page_h_mm: f64) -> (f64, f64) {
    let px = 96.0 / 25.4;
    ((page_w_mm - 28.0) * px, (page_h_mm - 36.0) * px)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_printed_report_keeps_every_element_inside_the_page() {
    // The speed slide's report (every rule, many zones, 27 cases) laid out
    // with its print rules at the text width of A4 and of Letter: no
    // element's box reaches past either side, the document is no wider
    // than the page, and nothing that must not break across pages (a row,
    // a chart, a rule, the approval block) is taller than one page.
    let sess = session().await;
    let c = &sess.c;
    pick_example(c, "speed-slide").await;
    let job = run_and_wait(c, "#run-check").await;
    let id = job.strip_prefix("checks/").expect("a check").to_string();
    for (paper, w_mm, h_mm) in [("a4", 210.0, 297.0), ("letter", 215.9, 279.4)] {
        let (w, h) = text_box_px(w_mm, h_mm);
        c.set_window_size(w.ceil() as u32 + 40, 1000)
            .await
            .expect("resize");
        c.goto(&format!("{}/api/v1/checks/{id}/report", sess.base))
            .await
            .expect("the report loads");
        let out = js(
            c,
            &format!(
                "const w = {w};
                 for (const s of document.styleSheets) for (const r of s.cssRules)
                   if (r.media && r.media.mediaText === 'print') r.media.mediaText = 'all';
                 document.documentElement.style.width = w + 'px';
                 document.documentElement.style.overflow = 'hidden';
                 const outside = [];
                 for (const el of document.body.querySelectorAll('*')) {{
                   const b = el.getBoundingClientRect();
                   if (b.width === 0 && b.height === 0) continue;
                   if (b.left < -0.5 || b.right > w + 0.5)
                     outside.push(el.tagName + (el.className ? '.' + el.className : '') + ' ' + b.left.toFixed(1) + '..' + b.right.toFixed(1));
                 }}
                 const tall = [];
                 for (const el of document.querySelectorAll('tr, svg, tbody.rule, .approval')) {{
                   const b = el.getBoundingClientRect();
                   if (b.height > {h}) tall.push(el.tagName + ' ' + b.height.toFixed(0));
                 }}
                 return {{outside, tall, width: document.body.scrollWidth,
                          elements: document.body.querySelectorAll('*').length}};"
            ),
        )
        .await;
        eprintln!(
            "{paper}: text box {w:.0} x {h:.0} px, {} elements, document {} px wide",
            out["elements"], out["width"]
        );
        assert!(out["elements"].as_u64().unwrap_or(0) > 200, "{out}");
        assert_eq!(out["outside"], json!([]), "{paper}: elements past the page");
        assert_eq!(out["tall"], json!([]), "{paper}: taller than a page");
        assert!(
            out["width"].as_f64().unwrap_or(f64::MAX) <= w.ceil() + 0.5,
            "{out}"
        );
        screenshot(c, &format!("report-print-{paper}.png")).await;
    }
    sess.end().await;
}
