//! The check's report printed to PDF by headless Chromium (WebDriver's Print
//! Page, no shrinking to fit) on A4 and on Letter, and the PDF read back
//! with lopdf: every page is the paper asked for, the text is printed at
//! its size (Chromium shrinks a document with anything wider than the
//! paper to fit it, so a smaller scale means something was too wide),
//! every mark on it (text
//! origins, lines, fills, table rules) lies inside the page's text box or,
//! for the running header and footer, in the margin bands above and below
//! it; no page holds only a scrap (its content spans at least a quarter of
//! the text box's height); a report over four pages opens with a contents
//! list whose every section is found, in order, as a numbered heading
//! further on; and every page's footer reads "page x of y".

use super::*;
use fantoccini::wd::{PrintConfiguration, PrintMargins, PrintSize};
use lopdf::{Document, Object};

/// PDF points per millimetre.
const PT_PER_MM: f64 = 72.0 / 25.4;
/// The report's `@page` margins (mm): top and bottom, left and right.
const MARGIN_TB_MM: f64 = 18.0;
const MARGIN_LR_MM: f64 = 14.0;
/// A mark may reach this far past the text box (pt): a table rule 1 CSS px
/// wide (0.75 pt) centred on the box's edge, and rounding.
const SLACK_PT: f64 = 1.0;

/// One printed page, as read back.
struct Page {
    /// Width and height (pt).
    size: (f64, f64),
    /// Marks past the text box and outside the margin bands, described.
    outside: Vec<String>,
    /// The vertical extent of the marks in the text box (pt).
    body_extent: f64,
    /// The largest scale any text is drawn at (pt per unit of its font
    /// size's space): 0.75 for the HTML's own text, printed at 96 CSS px
    /// to the inch; less where Chromium shrank the page to fit content
    /// wider than the paper (which it does even when asked not to), and
    /// for a chart's text scaled down with its SVG.
    text_scale: f64,
    /// The page's text, as lopdf extracts it.
    text: String,
}

type Matrix = [f64; 6];

/// `a` then `b`, as PDF composes `cm` onto the current matrix.
fn mul(a: &Matrix, b: &Matrix) -> Matrix {
    [
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
        a[4] * b[0] + a[5] * b[2] + b[4],
        a[4] * b[1] + a[5] * b[3] + b[5],
    ]
}

fn apply(m: &Matrix, x: f64, y: f64) -> (f64, f64) {
    (m[0] * x + m[2] * y + m[4], m[1] * x + m[3] * y + m[5])
}

fn number(o: &Object) -> f64 {
    match o {
        Object::Integer(i) => *i as f64,
        Object::Real(r) => *r,
        _ => f64::NAN,
    }
}

fn six(v: &[f64]) -> Matrix {
    let mut m = [f64::NAN; 6];
    for (o, x) in m.iter_mut().zip(v) {
        *o = *x;
    }
    m
}

/// Reads every page of `pdf`: its size, its marks (by following the
/// content stream's matrices: `q`/`Q`/`cm`, the text matrix of `BT`, `Tm`,
/// `Td` and `TD`, the points of `m`, `l`, `c` and `re`) and its text.
fn read_pdf(pdf: &[u8]) -> Vec<Page> {
    let doc = Document::load_mem(pdf).expect("Chromium's PDF reads");
    let mut pages = Vec::new();
    for (n, id) in doc.get_pages() {
        let dict = doc.get_dictionary(id).expect("a page dictionary");
        let media: Vec<f64> = dict
            .get(b"MediaBox")
            .and_then(|o| o.as_array())
            .expect("a MediaBox")
            .iter()
            .map(number)
            .collect();
        let (w, h) = (media[2] - media[0], media[3] - media[1]);
        let (lr, tb) = (MARGIN_LR_MM * PT_PER_MM, MARGIN_TB_MM * PT_PER_MM);
        let content = doc
            .get_and_decode_page_content(id)
            .expect("the page's content");
        let identity = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let (mut ctm, mut tm, mut lm) = (identity, identity, identity);
        let mut saved = Vec::new();
        let mut outside = Vec::new();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        // A path's points count once it is painted; a path ended by `n`
        // (a clip, as the page's own text box) marks nothing.
        let mut path: Vec<(f64, f64)> = Vec::new();
        let mut scale: f64 = 0.0;
        for op in &content.operations {
            let v: Vec<f64> = op.operands.iter().map(number).collect();
            let mut marks = Vec::new();
            let mut is_text = false;
            match op.operator.as_str() {
                "f" | "F" | "f*" | "S" | "s" | "B" | "B*" | "b" | "b*" => {
                    marks = std::mem::take(&mut path);
                }
                "n" => path.clear(),
                "q" => saved.push(ctm),
                "Q" => ctm = saved.pop().unwrap_or(identity),
                "cm" => ctm = mul(&six(&v), &ctm),
                "BT" => (tm, lm) = (identity, identity),
                "Tm" => (tm, lm) = (six(&v), six(&v)),
                "Td" | "TD" => {
                    lm = mul(&[1.0, 0.0, 0.0, 1.0, v[0], v[1]], &lm);
                    tm = lm;
                }
                "Tj" | "TJ" | "'" | "\"" => {
                    let m = mul(&tm, &ctm);
                    let (x, y) = apply(&m, 0.0, 0.0);
                    marks.push((x, y));
                    if y >= tb && y <= h - tb {
                        // The body's text; the header's and footer's are
                        // never shrunk.
                        scale = scale.max(m[0].hypot(m[1]));
                    }
                    is_text = true;
                }
                "m" | "l" => path.push(apply(&ctm, v[0], v[1])),
                "c" => path.push(apply(&ctm, v[4], v[5])),
                "re" => {
                    path.push(apply(&ctm, v[0], v[1]));
                    path.push(apply(&ctm, v[0] + v[2], v[1] + v[3]));
                }
                _ => {}
            }
            for (x, y) in marks {
                let in_x = x >= lr - SLACK_PT && x <= w - lr + SLACK_PT;
                let in_body = y >= tb - SLACK_PT && y <= h - tb + SLACK_PT;
                // The running header and footer: text in the margin bands,
                // across the text box's width.
                let in_band = is_text && (y < tb || y > h - tb) && y >= 0.0 && y <= h;
                if in_x && in_body {
                    lo = lo.min(y);
                    hi = hi.max(y);
                } else if !(in_x && in_band) {
                    outside.push(format!(
                        "page {n}: {} at ({x:.1}, {y:.1}) pt, text box x {lr:.1}..{:.1}, y {tb:.1}..{:.1}",
                        op.operator,
                        w - lr,
                        h - tb
                    ));
                }
            }
        }
        pages.push(Page {
            size: (w, h),
            outside,
            body_extent: (hi - lo).max(0.0),
            text_scale: scale,
            text: doc.extract_text(&[n]).expect("the page's text"),
        });
    }
    pages
}

/// Text without spaces or line breaks, its ligatures spelled out: a heading
/// reads the same however it wrapped.
fn compact(s: &str) -> String {
    s.replace('\u{FB01}', "fi")
        .replace('\u{FB02}', "fl")
        .replace('\u{FB00}', "ff")
        .replace("&amp;", "&")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect()
}

/// The contents list of the report's HTML: each entry's label and title.
fn contents_of(html: &str) -> Vec<String> {
    let nav = html
        .split("<nav class=\"contents\">")
        .nth(1)
        .and_then(|s| s.split("</nav>").next())
        .unwrap_or("");
    nav.split("<li>")
        .skip(1)
        .map(|li| {
            // Tags out: "<a ..><span ..>3</span> Rules applied</a></li>".
            let mut out = String::new();
            let mut in_tag = false;
            for ch in li.chars() {
                match ch {
                    '<' => in_tag = true,
                    '>' => in_tag = false,
                    c if !in_tag => out.push(c),
                    _ => {}
                }
            }
            out
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_report_printed_to_pdf_on_a4_and_letter_keeps_to_its_pages() {
    let sess = session().await;
    let c = &sess.c;
    for example in ["family-tube", "speed-slide"] {
        c.goto(&format!("{}/", sess.base))
            .await
            .expect("the page loads");
        pick_example(c, example).await;
        // The speed slide's check with hints: their table must keep to the
        // page too.
        let hinted = example == "speed-slide";
        let ticked = js(c, "return document.getElementById('check-hints').checked;").await;
        if ticked != json!(hinted) {
            c.find(Locator::Css("#check-hints"))
                .await
                .expect("the hints box")
                .click()
                .await
                .expect("toggled");
        }
        let job = run_and_wait(c, "#run-check").await;
        let id = job.strip_prefix("checks/").expect("a check").to_string();
        let url = format!("{}/api/v1/checks/{id}/report", sess.base);
        c.goto(&url).await.expect("the report loads");
        let html = js(c, "return document.documentElement.outerHTML;").await;
        let entries = contents_of(html.as_str().unwrap_or(""));
        for (paper, w_mm, h_mm) in [("A4", 210.0, 297.0), ("Letter", 215.9, 279.4)] {
            let config = PrintConfiguration::builder()
                .size(PrintSize {
                    width: w_mm / 10.0,
                    height: h_mm / 10.0,
                })
                .margins(PrintMargins {
                    top: MARGIN_TB_MM / 10.0,
                    bottom: MARGIN_TB_MM / 10.0,
                    left: MARGIN_LR_MM / 10.0,
                    right: MARGIN_LR_MM / 10.0,
                })
                .shrink_to_fit(false)
                .background(true)
                .build()
                .expect("a print configuration");
            let pdf = c.print(config).await.expect("Chromium prints the report");
            std::fs::write(
                artifacts().join(format!("report-{example}-{}.pdf", paper.to_lowercase())),
                &pdf,
            )
            .expect("the PDF written");
            let pages = read_pdf(&pdf);
            let what = format!("{example} on {paper}");
            eprintln!(
                "{what}: {} pages, body extents {:?} pt",
                pages.len(),
                pages
                    .iter()
                    .map(|p| p.body_extent.round())
                    .collect::<Vec<_>>()
            );
            assert!(pages.len() > 4, "{what}: {} pages", pages.len());
            let printed: String = pages.iter().map(|p| p.text.as_str()).collect();
            assert_eq!(
                printed.contains("What would pass"),
                hinted,
                "{what}: the hints section is printed exactly when asked for"
            );
            // Nothing was shrunk to fit: the HTML's text is at 0.75 pt per
            // CSS px on some page and larger on none.
            let largest = pages.iter().map(|p| p.text_scale).fold(0.0, f64::max);
            assert!(
                (largest - 0.75).abs() < 0.002,
                "{what}: text printed at {largest:.4} pt per px, not 0.75: shrunk to fit something too wide"
            );
            let (want_w, want_h) = (w_mm * PT_PER_MM, h_mm * PT_PER_MM);
            let text_h = want_h - 2.0 * MARGIN_TB_MM * PT_PER_MM;
            for (i, p) in pages.iter().enumerate() {
                assert!(
                    (p.size.0 - want_w).abs() < 1.5 && (p.size.1 - want_h).abs() < 1.5,
                    "{what}: page {} is {:?} pt, not {paper}",
                    i + 1,
                    p.size
                );
                assert_eq!(
                    p.outside,
                    Vec::<String>::new(),
                    "{what}: marks off the text box"
                );
                assert!(
                    p.body_extent >= 0.25 * text_h,
                    "{what}: page {} holds a scrap: its content spans {:.0} of {text_h:.0} pt: {}",
                    i + 1,
                    p.body_extent,
                    p.text
                );
                let footer = compact(&format!("page {} of {}", i + 1, pages.len()));
                assert!(
                    compact(&p.text).contains(&footer),
                    "{what}: page {} has no \"page {} of {}\"",
                    i + 1,
                    i + 1,
                    pages.len()
                );
            }
            // The contents on page 1, then every section's heading in its
            // order, each on the same page as the one before or later.
            assert!(entries.len() >= 8, "{what}: contents {entries:?}");
            assert!(
                compact(&pages[0].text).contains("Contents"),
                "{what}: no contents on page 1"
            );
            let texts: Vec<String> = pages.iter().map(|p| compact(&p.text)).collect();
            let last = compact(entries.last().expect("an entry"));
            let (mut page, mut at) = (
                0,
                texts[0].find(&last).expect("the contents' last entry") + last.len(),
            );
            for e in &entries {
                let want = compact(e);
                let found = (page..texts.len()).find_map(|k| {
                    let from = if k == page { at } else { 0 };
                    texts[k][from..].find(&want).map(|off| (k, from + off))
                });
                let (k, off) = found.unwrap_or_else(|| {
                    panic!(
                        "{what}: the heading \"{e}\" is not found after page {}",
                        page + 1
                    )
                });
                (page, at) = (k, off + want.len());
            }
        }
    }
    sess.end().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_revisions_compared_on_the_page_overlay_their_axes_and_g() {
    // The family tube on screen as the new revision, its short version
    // chosen as the old: one stretch changed (the short one's end is the
    // long one's 41 m more), both axes and both G curves drawn, every rule
    // in both; then a phone's width; then a new design clears it.
    let sess = session().await;
    let c = &sess.c;
    pick_example(c, "family-tube").await;
    wait_js(
        c,
        "[...document.querySelectorAll('#old-example option')].some(o => o.value === 'family-short')",
    )
    .await;
    js(
        c,
        "const s = document.getElementById('old-example'); s.value = 'family-short'; s.dispatchEvent(new Event('change'));",
    )
    .await;
    wait_js(
        c,
        "document.getElementById('old-text').value.includes('Family Tube Short')",
    )
    .await;
    c.find(Locator::Css("#run-diff"))
        .await
        .expect("the button")
        .click()
        .await
        .expect("click");
    wait_js(
        c,
        "document.getElementById('diff-result').dataset.state === 'done'",
    )
    .await;
    let out = js(
        c,
        "const rows = (id) => [...document.querySelectorAll(`#${id} tbody tr`)].map(tr => [...tr.children].map(td => td.textContent));
         return {changes: rows('diff-changes'), rules: rows('diff-rules'), zones: rows('diff-zones'),
                 top: document.querySelectorAll('#diff-top polyline').length,
                 side: document.querySelectorAll('#diff-side polyline').length,
                 g: document.querySelectorAll('#diff-g polyline').length,
                 summary: document.getElementById('diff-summary').textContent,
                 errors: document.getElementById('diff-errors').textContent};",
    )
    .await;
    eprintln!("{out}");
    assert_eq!(out["errors"], "", "{out}");
    let changes = out["changes"].as_array().expect("rows");
    assert_eq!(changes.len(), 1, "{out}");
    // Old is the short one: the new (family tube) adds 41.1 m at its end.
    assert_eq!(changes[0][0], "changed");
    assert!(
        changes[0][3]
            .as_str()
            .unwrap_or("")
            .contains("added at the old 49.8 m"),
        "{out}"
    );
    // Both axes, and the stretch added, in each view; both G curves.
    assert_eq!(out["top"], 3, "{out}");
    assert_eq!(out["side"], 3, "{out}");
    assert_eq!(out["g"], 2, "{out}");
    assert_eq!(out["rules"].as_array().map(Vec::len), Some(9), "{out}");
    screenshot(c, "diff-desktop.png").await;
    c.set_window_size(PHONE.0, PHONE.1).await.expect("resize");
    let wide = js(
        c,
        "return document.documentElement.scrollWidth <= window.innerWidth + 1;",
    )
    .await;
    assert_eq!(wide, json!(true), "the page is wider than a phone");
    js(
        c,
        "document.getElementById('diff-result').scrollIntoView();",
    )
    .await;
    screenshot(c, "diff-phone.png").await;
    c.set_window_size(DESKTOP.0, DESKTOP.1)
        .await
        .expect("resize");
    // Another design on screen: the comparison was of the one before.
    pick_example(c, "speed-slide").await;
    wait_js(c, "document.getElementById('diff-result').hidden").await;
    no_page_errors(c).await;
    sess.end().await;
}
