//! `report.html`: the report of `report.md` as one self-contained page, its figures
//! inline as SVG and a viewer of the Fig. 10 contact case (an `<iframe srcdoc>` holding
//! the page of `linkdyn view`), for reading in a browser without the folder around it.

use crate::cases::{Case, Links};
use crate::Study;
use linkdyn::scenario::JointKind;
use pulldown_cmark::{html, Event, Options, Parser, Tag, TagEnd};
use std::path::Path;

/// The case the report's viewer shows: Fig. 10's contact–impact joint with the softest
/// links (EI = 2.37e3 N m²), where both the impacts and the bending show.
pub fn viewer_case() -> Case {
    Case::paper(Links::all()[1], JointKind::Contact)
}

/// `<`, `>`, `&` and `"` as entities.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The inline SVG of the figure `stem` (from `dir/stem.svg`), or a note where it is
/// missing.
fn inline_svg(dir: &Path, stem: &str) -> String {
    match std::fs::read_to_string(dir.join(format!("{stem}.svg"))) {
        // The files start with an XML declaration, not allowed inside HTML.
        Ok(svg) => {
            let body = svg.find("<svg").map_or(svg.as_str(), |k| &svg[k..]);
            format!("<figure class=\"figure\">{body}</figure>")
        }
        Err(e) => format!("<p><em>{stem}.svg: {}</em></p>", escape(&e.to_string())),
    }
}

/// Markdown to HTML, every image (`![..](stem.png)`) replaced by its SVG inline; also the
/// stems inlined.
fn body(markdown: &str, dir: &Path) -> (String, Vec<String>) {
    let mut events = Vec::new();
    let mut inlined = Vec::new();
    let mut in_image = false;
    for event in Parser::new_ext(markdown, Options::ENABLE_TABLES) {
        match event {
            Event::Start(Tag::Image { dest_url, .. }) => {
                let stem = dest_url.trim_end_matches(".png").trim_end_matches(".svg");
                events.push(Event::Html(inline_svg(dir, stem).into()));
                inlined.push(stem.to_string());
                in_image = true;
            }
            Event::End(TagEnd::Image) => in_image = false,
            _ if in_image => {}
            other => events.push(other),
        }
    }
    let mut out = String::new();
    html::push_html(&mut out, events.into_iter());
    (out, inlined)
}

/// The page: the report, every figure of the study inline (once), and the viewer.
pub fn page(study: &Study, markdown: &str, dir: &Path, figures: &[&str]) -> String {
    let (report, inlined) = body(markdown, dir);
    let mut figures_html = String::new();
    for stem in figures.iter().filter(|s| !inlined.iter().any(|i| i == *s)) {
        figures_html.push_str(&inline_svg(dir, stem));
    }
    let case = viewer_case();
    let viewer = study
        .results
        .iter()
        .find(|r| r.case == case)
        .map(|r| {
            let columns: Vec<(String, Vec<f64>)> = r
                .run
                .series
                .columns()
                .iter()
                .map(|c| (c.name.to_string(), c.values.to_vec()))
                .collect();
            match linkdyn_view::scene::of_run(&columns, &r.scenario, linkdyn_view::MAX_FRAMES) {
                Ok(scene) => format!(
                    "<h2>Viewer: {}</h2>\n<p>The mechanism of the case <code>{}</code> to scale \
                     (deflections magnified), the journal in its bearing, and the current, torque \
                     and contact force; space plays, the arrows step, a click on a plot jumps \
                     there.</p>\n<iframe class=\"viewer\" title=\"viewer\" srcdoc=\"{}\"></iframe>",
                    escape(&case.id()),
                    escape(&case.id()),
                    escape(&linkdyn_view::html::page(&scene))
                ),
                Err(e) => format!("<p><em>viewer: {}</em></p>", escape(&e.to_string())),
            }
        })
        .unwrap_or_default();
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>linkdyn report</title>\n<style>\n\
         body {{ font: 15px/1.5 system-ui, sans-serif; max-width: 1200px; margin: 0 auto; padding: 12px 20px; color: #222; }}\n\
         table {{ border-collapse: collapse; margin: 10px 0; font-size: 13px; }}\n\
         th, td {{ border: 1px solid #ccc; padding: 3px 7px; text-align: right; }}\n\
         th {{ background: #f0f0f0; }}\n\
         code {{ background: #f4f4f4; padding: 0 3px; }}\n\
         .figure svg {{ max-width: 100%; height: auto; }}\n\
         .viewer {{ width: 100%; height: 1120px; border: 1px solid #ccc; }}\n\
         </style>\n</head>\n<body>\n{report}\n<h2>All figures</h2>\n{figures_html}\n{viewer}\n</body>\n</html>\n"
    )
}
