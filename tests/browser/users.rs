//! What a reviewer meets on the page, run by run: a new run takes the old
//! result off the screen and shows its progress where the result will be;
//! a run refused or a job failed shows its errors with their fields; the
//! check rides the choices made above it and says so; the text typed stays
//! as typed; a CAD CSV is read in the units and up axis chosen beside the
//! upload; the check's charts judge a flight whole and keep their labels
//! clear at 1400 and 390 px.

use super::*;

/// Replaces the page's `fetch` for the paths in `stubs` (path -> job
/// document) and delays the first GET of any path starting with `slow` by
/// `ms`: a failed job, or a slow poll, made certain.
async fn stub_fetch(c: &Client, stubs: Value, slow: &str, ms: u64) {
    js(
        c,
        &format!(
            "const stubs = {stubs}; const slow = {slow}; let delayed = false; const f = window.fetch.bind(window);
             window.fetch = async (url, init) => {{
               const p = new URL(String(url), location.href).pathname;
               if (stubs[p]) return new Response(JSON.stringify(stubs[p]), {{status: 200, headers: {{'Content-Type': 'application/json'}}}});
               if (slow && !delayed && p.startsWith(slow) && p !== slow && !(init && init.method === 'POST')) {{
                 delayed = true; await new Promise((r) => setTimeout(r, {ms}));
               }}
               return f(url, init);
             }};",
            slow = json!(slow)
        ),
    )
    .await;
}

async fn text_of(c: &Client, id: &str) -> String {
    js(
        c,
        &format!("return document.getElementById('{id}').textContent;"),
    )
    .await
    .as_str()
    .unwrap_or_default()
    .to_string()
}

/// Sets an input's value as a user typing it would.
async fn type_into(c: &Client, id: &str, value: &str) {
    js(
        c,
        &format!(
            "const e = document.getElementById('{id}'); e.value = {}; e.dispatchEvent(new Event('input')); e.dispatchEvent(new Event('change'));",
            json!(value)
        ),
    )
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_run_replaces_the_result_and_a_failure_names_its_field() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    defaults_read(c).await;
    // The progress bar is in the result panel, where the result will be.
    assert_eq!(
        js(
            c,
            "return !!document.getElementById('progress-box').closest('.panel.result');"
        )
        .await,
        json!(true)
    );

    // A run keeps the text and the example chosen as they were.
    pick_example(c, "family-tube").await;
    let typed = js(c, "return document.getElementById('design-text').value;").await;
    run_and_wait(c, "#run").await;
    assert!(verdict(c).await.is_string());
    assert_eq!(
        js(c, "return document.getElementById('design-text').value;").await,
        typed
    );
    assert_eq!(
        js(c, "return document.getElementById('example').value;").await,
        json!("family-tube")
    );

    // A raft in the 1 m tube is refused: the tube's verdict and tiles go,
    // and the refusal names its field, in the result panel and under Run.
    choose(c, "#rider", "raft").await;
    click(c, "#run").await;
    wait_js(
        c,
        "document.getElementById('verdict').dataset.state === 'failed'",
    )
    .await;
    assert_eq!(verdict(c).await, Value::Null, "no verdict beside a refusal");
    let panel = text_of(c, "verdict").await;
    assert!(
        panel.contains("options.rider") && panel.contains("does not fit"),
        "{panel}"
    );
    assert!(text_of(c, "run-errors").await.contains("options.rider"));
    assert_eq!(
        text_of(c, "summary").await,
        "",
        "the old run's tiles are gone"
    );
    assert_eq!(
        js(c, "return document.querySelectorAll('#charts svg').length;").await,
        json!(0)
    );

    // A job that failed in the service shows its problem's fields too.
    let failed = json!({"/api/v1/simulations/stub-failed": {
        "id": "stub-failed", "kind": "simulation", "status": "failed", "progress": 0.4,
        "error": {"type": "https://slidecheck.example/problems/invalid-input", "title": "Invalid input", "status": 422,
                  "detail": "1 problem found; see `errors`",
                  "errors": [{"field": "options.rider", "message": "the rider \"raft\" does not fit"}]}}});
    stub_fetch(c, failed, "", 0).await;
    js(c, "location.hash = '#/simulations/stub-failed';").await;
    wait_js(c, "document.getElementById('verdict').dataset.state === 'failed' && document.getElementById('verdict').textContent.includes('stub-failed')").await;
    let panel = text_of(c, "verdict").await;
    assert!(
        panel.contains("failed")
            && panel.contains("Invalid input")
            && panel.contains("options.rider"),
        "{panel}"
    );

    // The check rides the choices made above it, and says so beside its
    // button: the adult again, and a friction of 0.3 as its one friction.
    c.goto(&format!("{base}/")).await.expect("the page");
    defaults_read(c).await;
    pick_example(c, "family-tube").await;
    let before = text_of(c, "check-uses").await;
    assert!(
        before.contains("27 cases") && before.contains("child, adult, heavy"),
        "{before}"
    );
    choose(c, "#rider", "child").await;
    type_into(c, "friction", "0.3").await;
    let uses = text_of(c, "check-uses").await;
    assert!(
        uses.contains("3 cases")
            && uses.contains("child (the rider chosen)")
            && uses.contains("friction 0.3 (the friction given)"),
        "{uses}"
    );
    // While the check runs, the result panel says so (its first poll is
    // held back 2 s so that the test sees it running).
    stub_fetch(c, json!({}), "/api/v1/checks/", 2000).await;
    click(c, "#run-check").await;
    // Running from the click on ("Submitting ..."), and named once the
    // service has answered the submission: wait for the second.
    wait_js(
        c,
        "document.getElementById('verdict').dataset.state === 'running' \
         && document.getElementById('verdict').textContent.includes('Acceptance check')",
    )
    .await;
    let running = text_of(c, "verdict").await;
    assert!(
        running.contains("Acceptance check") && !running.contains("Pick an example"),
        "{running}"
    );
    wait_js(c, "document.getElementById('verdict').dataset.verdict").await;
    let id = js(c, "return location.hash.replace('#/checks/', '');").await;
    let id = id.as_str().expect("a check id").to_string();
    let job = fetch_json(c, &format!("/api/v1/checks/{id}")).await;
    let r = &job["result"];
    let cases = r["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 3, "{}", r["cases"]);
    for case in cases {
        assert_eq!(
            (case["rider"].clone(), case["friction"].clone()),
            (json!("child"), json!(0.3))
        );
    }
    // The dispatch tile numbers the case from 1, as the report does, and
    // says how its ride ended.
    let d = &r["dispatch"];
    let k = d["blocked_by_case"]
        .as_u64()
        .expect("a child at friction 0.3 does not get through");
    let outcome = cases[k as usize]["outcome"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    let words = match outcome.as_str() {
        "stalled" => "stops in the chute",
        "time_limit" => "hits the time limit",
        other => panic!("outcome {other}"),
    };
    let tiles = text_of(c, "summary").await;
    assert!(
        tiles.contains(&format!("none: case {} {words}", k + 1)),
        "{tiles}"
    );
    screenshot(c, "runs-check-choices-desktop.png").await;
    open_at(c, PHONE, &format!("{base}/#/checks/{id}")).await;
    screenshot(c, "runs-check-choices-phone.png").await;
    super::measured::element_screenshot(c, "#summary", "runs-dispatch-tile-phone.png").await;
    no_page_errors(c).await;

    // The design as typed: keys in the order written, kept on screen after
    // the run and answered byte for byte by the job's /design.
    c.set_window_size(DESKTOP.0, DESKTOP.1)
        .await
        .expect("resize");
    c.goto(&format!("{base}/")).await.expect("the page");
    defaults_read(c).await;
    let typed = js(
        c,
        "return fetch('/api/v1/examples/family-short').then(r => r.json()).then(d => { const o = {}; for (const k of Object.keys(d).reverse()) o[k] = d[k]; o.name = 'Keys as written'; return JSON.stringify(o, null, 1); });",
    )
    .await;
    let typed = typed.as_str().expect("the design text").to_string();
    type_into(c, "design-text", &typed).await;
    wait_js(
        c,
        "document.getElementById('geometry-info').textContent.includes('Keys as written')",
    )
    .await;
    let job = run_and_wait(c, "#run").await;
    assert_eq!(
        js(c, "return document.getElementById('design-text').value;").await,
        json!(typed)
    );
    let id = job.strip_prefix("simulations/").expect("a simulation");
    let posted = js(
        c,
        &format!("return fetch('/api/v1/simulations/{id}/design').then(r => r.text());"),
    )
    .await;
    let compact = js(
        c,
        &format!("return JSON.stringify(JSON.parse({}));", json!(typed)),
    )
    .await;
    assert_eq!(
        posted, compact,
        "the design's bytes as the page posted them"
    );
    let resolved = fetch_json(c, &format!("/api/v1/simulations/{id}/design?resolved=true")).await;
    assert_eq!(resolved["axis"], "elements", "{resolved}");
    no_page_errors(c).await;
    sess.end().await;
}

/// 3.95 rad of a circle of radius 6 m falling 6.32 m (the browser tests'
/// centreline), in millimetres with y up; with `metres`, the same points in
/// metres with z up.
fn arc_csv(metres: bool) -> String {
    let mut text = String::from("x,y,z\n");
    for i in 0..80 {
        let a = i as f64 * 0.05;
        let (x, across, up) = (6.0 * a.sin(), 6.0 * (1.0 - a.cos()), 12.0 - 0.08 * i as f64);
        text.push_str(&if metres {
            format!("{x:.4},{across:.4},{up:.4}\n")
        } else {
            format!(
                "{:.1},{:.1},{:.1}\n",
                1000.0 * x,
                1000.0 * up,
                1000.0 * across
            )
        });
    }
    text
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cad_csv_is_read_in_the_units_and_up_axis_chosen_beside_it() {
    let sess = session().await;
    let c = &sess.c;
    defaults_read(c).await;
    // The page's icon is there: no 404 at every load.
    let icon = js(c, "const l = document.querySelector('link[rel=icon]'); return fetch(l.href).then(r => [r.status, r.headers.get('content-type')]);").await;
    assert_eq!(icon[0], json!(200), "{icon}");
    assert!(
        icon[1]
            .as_str()
            .is_some_and(|t| t.starts_with("image/svg+xml")),
        "{icon}"
    );

    // An example's findings on screen, then a CSV in mm that the service
    // refuses in metres: the findings go with the design they were of.
    pick_example(c, "family-tube").await;
    assert!(text_of(c, "geometry-info").await.contains("Design audit"));
    let text = arc_csv(false);
    upload_csv(c, &sess.data.path().join("quarter-mm-y-up.csv"), &text).await;
    wait_js(
        c,
        "document.getElementById('design-errors').textContent.includes('set units to \"mm\"')",
    )
    .await;
    assert_eq!(text_of(c, "geometry-info").await, "", "no stale findings");
    assert_eq!(
        js(
            c,
            "return document.querySelectorAll('#top-view .axis-layer line').length;"
        )
        .await,
        json!(0)
    );

    // Millimetres and y up, chosen beside the upload: the same file is
    // read again in that frame, as the service reads it with those fields.
    choose(c, "#csv-units", "mm").await;
    choose(c, "#csv-up", "y").await;
    wait_js(c, "document.getElementById('design-text').value.includes('\"up_axis\": \"y\"') && document.querySelectorAll('#top-view .axis-layer line').length > 20").await;
    let read = post_from_page(
        c,
        "/api/v1/geometry?name=quarter-mm-y-up&units=mm&up_axis=y",
        "text/csv",
        &text,
    )
    .await;
    let shown = js(
        c,
        "return JSON.parse(document.getElementById('design-text').value);",
    )
    .await;
    assert_eq!(shown, read["design"]);
    let len = read["length_m"].as_f64().expect("a length");
    // The same chute as its points in metres with z up.
    let metres = post_from_page(c, "/api/v1/geometry", "text/csv", &arc_csv(true)).await;
    let want = metres["length_m"].as_f64().expect("a length");
    assert!(
        (len - want).abs() < 1e-3 && want > 24.0,
        "{len} m against {want} m"
    );
    assert_eq!(text_of(c, "design-errors").await, "");
    let info = text_of(c, "geometry-info").await;
    assert!(info.contains(&format!("axis {len:.1} m long")), "{info}");
    screenshot(c, "csv-frame-desktop.png").await;
    c.set_window_size(PHONE.0, PHONE.1).await.expect("resize");
    screenshot(c, "csv-frame-phone.png").await;
    super::measured::element_screenshot(c, ".panel.input", "csv-frame-inputs-phone.png").await;
    no_page_errors(c).await;
    sess.end().await;
}

/// Every chart on the page: x-axis numbers that overlap the unit at the
/// right end, and limit labels with a series vertex inside them.
async fn chart_clashes(c: &Client) -> Value {
    js(
        c,
        "return [...document.querySelectorAll('#charts svg[data-chart]')].flatMap(svg => {
           const over = (a, b) => a.x < b.x + b.width && b.x < a.x + a.width && a.y < b.y + b.height && b.y < a.y + a.height;
           const unit = svg.querySelector('text.x-unit');
           const out = [];
           if (unit) for (const t of svg.querySelectorAll('text.x-tick')) if (over(t.getBBox(), unit.getBBox())) out.push(`${svg.dataset.chart}: tick ${t.textContent} on the unit`);
           const pts = [...svg.querySelectorAll('path.series-line')].flatMap(p => (p.getAttribute('d').match(/-?[0-9.]+,-?[0-9.]+/g) || []).map(xy => xy.split(',').map(Number)));
           const width = svg.viewBox.baseVal.width;
           for (const l of svg.querySelectorAll('text.ref-label')) {
             const b = l.getBBox();
             if (b.x < 0 || b.x + b.width > width) out.push(`${svg.dataset.chart}: the label ${l.textContent} leaves the chart`);
             const hit = pts.find(([x, y]) => x > b.x && x < b.x + b.width && y > b.y && y < b.y + b.height);
             if (hit) out.push(`${svg.dataset.chart}: a line through the label ${l.textContent} (${[b.x, b.y, b.width, b.height].map(Math.round)} at ${hit.map(Math.round)})`);
           }
           return out;
         });",
    )
    .await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_check_s_charts_judge_a_flight_whole_and_keep_their_labels_clear() {
    let sess = session().await;
    let (c, base) = (&sess.c, sess.base.clone());
    defaults_read(c).await;
    pick_example(c, "speed-slide").await;
    let job = run_and_wait(c, "#run-check").await;
    let id = job.strip_prefix("checks/").expect("a check").to_string();
    let r = fetch_json(c, &format!("/api/v1/checks/{id}")).await["result"].clone();
    // The airborne chart plots, per bin, the flight that covers it: its
    // peak is the longest flight, the one the airborne zone judges.
    let longest = r["danger_zones"]
        .as_array()
        .expect("zones")
        .iter()
        .filter(|z| z["kind"] == "airborne")
        .filter_map(|z| z["duration_s"].as_f64())
        .fold(0.0, f64::max);
    assert!(longest > 0.25, "the speed slide's flight fails: {longest}");
    let peak = r["envelope"]["airborne_s"]["value"]
        .as_array()
        .expect("the column")
        .iter()
        .filter_map(Value::as_f64)
        .fold(0.0, f64::max);
    assert!(
        (peak - longest).abs() < 1e-9,
        "chart peak {peak} s, zone {longest} s"
    );
    let drawn = js(c, "const svg = document.querySelector('svg[data-chart=airborne]'); const ref = svg.querySelector('line[data-ref]'); const ys = (svg.querySelector('path.series-line').getAttribute('d').match(/-?[0-9.]+,-?[0-9.]+/g) || []).map(p => +p.split(',')[1]); return [+svg.dataset.yMax, +ref.getAttribute('y1'), Math.min(...ys), +ref.dataset.ref];").await;
    assert!(drawn[0].as_f64().unwrap_or(0.0) >= longest, "{drawn}");
    assert!(
        drawn[2].as_f64().unwrap_or(f64::MAX) < drawn[1].as_f64().unwrap_or(0.0),
        "the flight's line rises above the {} s limit line: {drawn}",
        drawn[3]
    );
    assert_eq!(chart_clashes(c).await, json!([]), "at 1400 px");
    screenshot(c, "check-charts-desktop.png").await;
    super::measured::element_screenshot(c, "#charts", "check-charts-desktop-charts.png").await;
    open_at(c, PHONE, &format!("{base}/#/checks/{id}")).await;
    assert_eq!(chart_clashes(c).await, json!([]), "at 390 px");
    screenshot(c, "check-charts-phone.png").await;
    for chart in ["speed", "airborne"] {
        super::measured::element_screenshot(
            c,
            &format!("svg[data-chart={chart}]"),
            &format!("check-chart-{chart}-phone.png"),
        )
        .await;
    }
    // A single ride's charts too (its speed chart has the run-out limit).
    c.set_window_size(DESKTOP.0, DESKTOP.1)
        .await
        .expect("resize");
    c.goto(&format!("{base}/")).await.expect("the page");
    let sim = run_example(c, "speed-slide").await;
    assert_eq!(chart_clashes(c).await, json!([]), "a ride at 1400 px");
    open_at(c, PHONE, &format!("{base}/#/simulations/{sim}")).await;
    assert_eq!(chart_clashes(c).await, json!([]), "a ride at 390 px");
    screenshot(c, "ride-charts-phone.png").await;
    super::measured::element_screenshot(c, "svg[data-chart=speed]", "ride-chart-speed-phone.png")
        .await;
    no_page_errors(c).await;
    sess.end().await;
}
