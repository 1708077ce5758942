//! An animated GIF of a scene: the mechanism and the bearing inset, frame by frame (for
//! slides and READMEs), drawn with plotters into memory and encoded with the `gif` crate.

use crate::scene::{Clearance, Scene, NODES};
use plotters::prelude::*;
use std::path::Path;

/// Picture size (pixels).
pub const SIZE: (u32, u32) = (720, 420);
/// Time each frame shows (1/100 s): 20 frames per second.
pub const DELAY_CS: u16 = 5;
const COLORS: [RGBColor; 3] = [
    RGBColor(21, 101, 192),
    RGBColor(198, 40, 40),
    RGBColor(46, 125, 50),
];

/// The scene's frames at `count` evenly spaced times (nearest frame).
pub fn frame_indices(scene: &Scene, count: usize) -> Vec<usize> {
    let n = scene.t.len();
    if n == 0 || count == 0 {
        return Vec::new();
    }
    (0..count)
        .map(|i| {
            if count == 1 {
                0
            } else {
                (i * (n - 1) + (count - 1) / 2) / (count - 1)
            }
        })
        .collect()
}

/// World (m) to pixels for the mechanism panel: equal scales, y up, a margin.
struct View {
    scale: f64,
    x0: f64,
    y0: f64,
    height: f64,
    top: f64,
}

/// Room above the mechanism for the time line, and right of it for the bearing inset.
const TOP: u32 = 30;
const INSET: u32 = 200;

impl View {
    fn new(scene: &Scene, (w, h): (u32, u32)) -> View {
        let w = if !scene.clearances.is_empty() {
            w - INSET
        } else {
            w
        };
        let h = h - TOP;
        let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for j in &scene.joints {
            for (x, y) in j.x.iter().zip(&j.y) {
                xmin = xmin.min(*x);
                xmax = xmax.max(*x);
                ymin = ymin.min(*y);
                ymax = ymax.max(*y);
            }
        }
        let span = (xmax - xmin).max(ymax - ymin).max(1e-9);
        let pad = 0.12 * span;
        let (xmin, xmax, ymin, ymax) = (xmin - pad, xmax + pad, ymin - pad, ymax + pad);
        let scale = (w as f64 / (xmax - xmin)).min(h as f64 / (ymax - ymin));
        View {
            scale,
            x0: xmin - (w as f64 / scale - (xmax - xmin)) / 2.0,
            y0: ymin - (h as f64 / scale - (ymax - ymin)) / 2.0,
            height: h as f64,
            top: TOP as f64,
        }
    }

    fn px(&self, x: f64, y: f64) -> (i32, i32) {
        (
            ((x - self.x0) * self.scale).round() as i32,
            (self.top + self.height - (y - self.y0) * self.scale).round() as i32,
        )
    }
}

fn draw_frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    scene: &Scene,
    view: &View,
    k: usize,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let ground: Vec<(i32, i32)> = scene
        .joints
        .iter()
        .filter(|j| j.ground)
        .map(|j| view.px(j.x[k], j.y[k]))
        .collect();
    root.draw(&PathElement::new(
        ground,
        RGBColor(150, 150, 150).stroke_width(1),
    ))?;
    for (i, b) in scene.bodies.iter().enumerate() {
        let (a, e) = (&scene.joints[b.from], &scene.joints[b.to]);
        let (dx, dy) = (e.x[k] - a.x[k], e.y[k] - a.y[k]);
        let len = dx.hypot(dy).max(1e-300);
        let (nx, ny) = (-dy / len, dx / len);
        let w = if b.modal.is_empty() {
            vec![0.0; NODES]
        } else {
            b.deflection(k)
        };
        let points: Vec<(i32, i32)> = (0..NODES)
            .map(|n| {
                let xi = n as f64 / (NODES - 1) as f64;
                let m = scene.magnification * w[n];
                view.px(a.x[k] + xi * dx + m * nx, a.y[k] + xi * dy + m * ny)
            })
            .collect();
        root.draw(&PathElement::new(points, COLORS[i % 3].stroke_width(5)))?;
    }
    for j in &scene.joints {
        let p = view.px(j.x[k], j.y[k]);
        if j.ground {
            root.draw(&Polygon::new(
                vec![p, (p.0 - 10, p.1 + 16), (p.0 + 10, p.1 + 16)],
                RGBColor(85, 85, 85).filled(),
            ))?;
        }
        root.draw(&Circle::new(p, 5, WHITE.filled()))?;
        root.draw(&Circle::new(p, 5, BLACK.stroke_width(2)))?;
    }
    let font = (linkdyn_plot::FAMILY, 15).into_font();
    root.draw(&Text::new(
        format!(
            "t = {:.4} s    deflection × {:.3e}",
            scene.t[k], scene.magnification
        ),
        (10, 10),
        font.clone(),
    ))?;
    let (w, h) = root.dim_in_pixel();
    // The insets in a column right of the mechanism, each in its slot of the height.
    let slot = (h as i32 - 10) / scene.clearances.len().max(1) as i32;
    let r_bearing = 80.min(slot / 2 - 14);
    for (i, c) in scene.clearances.iter().enumerate() {
        let centre = (w as i32 - 95, 5 + slot * i as i32 + slot / 2 - 7);
        draw_inset(root, c, k, centre, r_bearing, &font)?;
    }
    Ok(())
}

/// The inset of clearance `c` at frame `k`: the bearing of radius `r_bearing` about
/// `centre`, the journal's orbit and the journal, the contact force as an arrow.
fn draw_inset<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    c: &Clearance,
    k: usize,
    (cx, cy): (i32, i32),
    r_bearing: i32,
    font: &FontDesc,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let r_journal = (0.6 * r_bearing as f64).round() as i32;
    let gap = (r_bearing - r_journal) as f64;
    root.draw(&Circle::new((cx, cy), r_bearing, BLACK.stroke_width(2)))?;
    let orbit: Vec<(i32, i32)> =
        c.x.iter()
            .zip(&c.y)
            .map(|(x, y)| (cx + (gap * x).round() as i32, cy - (gap * y).round() as i32))
            .collect();
    root.draw(&PathElement::new(
        orbit,
        RGBColor(21, 101, 192).mix(0.3).stroke_width(1),
    ))?;
    let j = (
        cx + (gap * c.x[k]).round() as i32,
        cy - (gap * c.y[k]).round() as i32,
    );
    root.draw(&Circle::new(
        j,
        r_journal,
        RGBColor(198, 40, 40).stroke_width(2),
    ))?;
    if c.force.get(k).is_some_and(|f| *f > 0.0) {
        let fmax = c.force.iter().fold(0.0_f64, |m, f| m.max(*f));
        let norm = c.x[k].hypot(c.y[k]).max(1e-300);
        let len = 0.9 * r_bearing as f64 * c.force[k] / fmax;
        let end = (
            j.0 - (len * c.x[k] / norm).round() as i32,
            j.1 + (len * c.y[k] / norm).round() as i32,
        );
        root.draw(&PathElement::new(
            vec![j, end],
            RGBColor(46, 125, 50).stroke_width(3),
        ))?;
    }
    root.draw(&Text::new(
        format!("{}: |e|/c = {:.3}", c.name, c.x[k].hypot(c.y[k])),
        (cx - 55, cy + r_bearing + 4),
        font.clone(),
    ))?;
    Ok(())
}

/// Write `count` frames of `scene` as an animated GIF at `path`.
pub fn write_gif(scene: &Scene, path: &Path, count: usize) -> Result<(), String> {
    linkdyn_plot::register_font();
    let (w, h) = SIZE;
    let view = View::new(scene, (w, h));
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])
        .map_err(|e| format!("{}: {e}", path.display()))?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|e| e.to_string())?;
    let mut pixels = vec![0u8; 3 * (w * h) as usize];
    for k in frame_indices(scene, count) {
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            draw_frame(&root, scene, &view, k).map_err(|e| e.to_string())?;
            root.present().map_err(|e| e.to_string())?;
        }
        let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, &pixels, 10);
        frame.delay = DELAY_CS;
        encoder
            .write_frame(&frame)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}
