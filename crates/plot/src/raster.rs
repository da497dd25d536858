//! The scene's display list ([`crate::scene`]) rasterized with tiny-skia (anti-aliased paths),
//! text from the font embedded in this crate (DejaVu Sans, through ab_glyph): the frames of
//! `aeroarm animate`'s GIFs. No system font libraries.

use crate::scene::{color, nice_step, Camera, Prim, Rgba};
use crate::PlotError;
use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use tiny_skia::{FillRule, LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, StrokeDash, Transform};

/// An RGBA image the display list is drawn into. Pixel sizes of the list (line widths, text,
/// offsets) are multiplied by `scale` (1 for a 640 x 360 image).
pub struct Canvas {
    /// The image (premultiplied RGBA; opaque once cleared).
    pub pixmap: Pixmap,
    /// Multiplier of the list's pixel sizes.
    pub scale: f64,
    font: FontRef<'static>,
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], c[3]);
    p.anti_alias = true;
    p
}

impl Canvas {
    /// A `w` x `h` px canvas.
    pub fn new(w: u32, h: u32, scale: f64) -> Result<Self, PlotError> {
        let pixmap = Pixmap::new(w, h).ok_or_else(|| PlotError::Draw(format!("cannot allocate a {w} x {h} image")))?;
        let font = FontRef::try_from_slice(crate::chart::FONT_BYTES)
            .map_err(|_| PlotError::Draw("the embedded font fonts/DejaVuSans.ttf could not be parsed".into()))?;
        Ok(Self { pixmap, scale, font })
    }

    /// Width \[px\].
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height \[px\].
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Fill everything with `c`.
    pub fn clear(&mut self, c: Rgba) {
        self.pixmap.fill(tiny_skia::Color::from_rgba8(c[0], c[1], c[2], c[3]));
    }

    /// The colour at pixel (x, y) (the background must be opaque).
    pub fn pixel(&self, x: u32, y: u32) -> Option<Rgba> {
        let p = self.pixmap.pixel(x, y)?.demultiply();
        Some([p.red(), p.green(), p.blue(), p.alpha()])
    }

    /// Draw `list` through camera `cam`, back to front.
    pub fn draw(&mut self, list: &[Prim], cam: &Camera) {
        for p in list {
            self.prim(p, cam);
        }
    }

    fn prim(&mut self, p: &Prim, cam: &Camera) {
        let u = self.scale;
        match p {
            Prim::Path { pts, closed, style } => {
                let mut pb = PathBuilder::new();
                let mut last: Option<[f64; 2]> = None;
                let n = pts.len();
                for (i, &q) in pts.iter().enumerate() {
                    let q = cam.px(q);
                    match last {
                        None => pb.move_to(q[0] as f32, q[1] as f32),
                        // closer than half a pixel to the last point: skip (long traces)
                        Some(l) if (q[0] - l[0]).abs() < 0.5 && (q[1] - l[1]).abs() < 0.5 && i + 1 < n => continue,
                        Some(_) => pb.line_to(q[0] as f32, q[1] as f32),
                    }
                    last = Some(q);
                }
                if *closed {
                    pb.close();
                }
                let Some(path) = pb.finish() else { return };
                if let (Some(f), true) = (style.fill, *closed) {
                    self.pixmap.fill_path(&path, &paint(f), FillRule::Winding, Transform::identity(), None);
                }
                if let Some(s) = style.stroke {
                    let mut st = Stroke {
                        width: (style.width_px(cam.k / u) * u) as f32,
                        line_cap: LineCap::Butt,
                        line_join: LineJoin::Round,
                        ..Stroke::default()
                    };
                    if style.dash > 0.0 {
                        let d = (style.dash * u) as f32;
                        st.dash = StrokeDash::new(vec![d, d], 0.0);
                    }
                    self.pixmap.stroke_path(&path, &paint(s), &st, Transform::identity(), None);
                }
            }
            Prim::Circle { c, r, style } => {
                let q = cam.px(*c);
                let Some(path) = PathBuilder::from_circle(q[0] as f32, q[1] as f32, (r * cam.k) as f32) else { return };
                if let Some(f) = style.fill {
                    self.pixmap.fill_path(&path, &paint(f), FillRule::Winding, Transform::identity(), None);
                }
                if let Some(s) = style.stroke {
                    let st = Stroke { width: (style.width_px(cam.k / u) * u) as f32, ..Stroke::default() };
                    self.pixmap.stroke_path(&path, &paint(s), &st, Transform::identity(), None);
                }
            }
            Prim::Arrow { from, to, width, color } => {
                let (a, b) = (cam.px(*from), cam.px(*to));
                self.arrow_px(a, b, width * u, *color);
            }
            Prim::Text { at, offset, text, size, color, right } => {
                let q = cam.px(*at);
                let w = if *right { self.text_width(text, size * u) } else { 0.0 };
                self.text(text, q[0] + offset[0] * u - w, q[1] + offset[1] * u, size * u, *color);
            }
        }
    }

    /// An arrow from `a` to `b` \[px\]: shaft `width` px wide (round cap), filled head.
    pub fn arrow_px(&mut self, a: [f64; 2], b: [f64; 2], width: f64, c: Rgba) {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len.is_nan() || len <= 2.0 * self.scale {
            return;
        }
        let (ux, uy) = (dx / len, dy / len);
        let head = (len * 0.45).min(width * 2.0 + 5.0 * self.scale);
        let mut pb = PathBuilder::new();
        pb.move_to(a[0] as f32, a[1] as f32);
        pb.line_to((b[0] - ux * head * 0.8) as f32, (b[1] - uy * head * 0.8) as f32);
        if let Some(path) = pb.finish() {
            let st = Stroke { width: width as f32, line_cap: LineCap::Round, ..Stroke::default() };
            self.pixmap.stroke_path(&path, &paint(c), &st, Transform::identity(), None);
        }
        let (bx, by) = (b[0] - ux * head, b[1] - uy * head);
        let mut pb = PathBuilder::new();
        pb.move_to(b[0] as f32, b[1] as f32);
        pb.line_to((bx - uy * head * 0.45) as f32, (by + ux * head * 0.45) as f32);
        pb.line_to((bx + uy * head * 0.45) as f32, (by - ux * head * 0.45) as f32);
        pb.close();
        if let Some(path) = pb.finish() {
            self.pixmap.fill_path(&path, &paint(c), FillRule::Winding, Transform::identity(), None);
        }
    }

    /// A filled rectangle \[px\].
    pub fn rect_px(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgba) {
        if let Some(r) = tiny_skia::Rect::from_ltrb(x0 as f32, y0 as f32, x1 as f32, y1 as f32) {
            self.pixmap.fill_rect(r, &paint(c), Transform::identity(), None);
        }
    }

    /// A filled disc \[px\].
    pub fn disc_px(&mut self, c: [f64; 2], r: f64, col: Rgba) {
        if let Some(path) = PathBuilder::from_circle(c[0] as f32, c[1] as f32, r as f32) {
            self.pixmap.fill_path(&path, &paint(col), FillRule::Winding, Transform::identity(), None);
        }
    }

    /// Width of `s` at `size` px \[px\].
    pub fn text_width(&self, s: &str, size: f64) -> f64 {
        let f = self.font.as_scaled(PxScale::from(size as f32));
        let mut w = 0.0f32;
        let mut prev = None;
        for ch in s.chars() {
            let id = f.glyph_id(ch);
            if let Some(p) = prev {
                w += f.kern(p, id);
            }
            w += f.h_advance(id);
            prev = Some(id);
        }
        w as f64
    }

    /// Text with the left end of its baseline at (x, y) \[px\], `size` px, blended by coverage.
    pub fn text(&mut self, s: &str, x: f64, y: f64, size: f64, c: Rgba) {
        let scale = PxScale::from(size as f32);
        let f = self.font.as_scaled(scale);
        let (w, h) = (self.pixmap.width() as i32, self.pixmap.height() as i32);
        let mut pen = x as f32;
        let mut prev = None;
        let data = self.pixmap.data_mut();
        for ch in s.chars() {
            let id = f.glyph_id(ch);
            if let Some(p) = prev {
                pen += f.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scale, ab_glyph::point(pen, y as f32));
            pen += f.h_advance(id);
            prev = Some(id);
            let Some(og) = self.font.outline_glyph(glyph) else { continue };
            let bb = og.px_bounds();
            og.draw(|gx, gy, cov| {
                let (px, py) = (bb.min.x as i32 + gx as i32, bb.min.y as i32 + gy as i32);
                if px < 0 || py < 0 || px >= w || py >= h {
                    return;
                }
                let a = cov.clamp(0.0, 1.0) * c[3] as f32 / 255.0;
                let i = (py * w + px) as usize * 4;
                for k in 0..3 {
                    let d = data[i + k] as f32;
                    data[i + k] = (d + (c[k] as f32 - d) * a).round() as u8;
                }
                data[i + 3] = (data[i + 3] as f32 + (255.0 - data[i + 3] as f32) * a).round() as u8;
            });
        }
    }

    /// The metre grid of the view (lines every 1, 2 or 5 x 10^k m, about ten across), labelled,
    /// over the top `h` px.
    pub fn grid(&mut self, cam: &Camera, h: f64) {
        let w = self.pixmap.width() as f64;
        let (wx0, wx1) = (-cam.ox / cam.k, (w - cam.ox) / cam.k);
        let (wy0, wy1) = ((cam.oy - h) / cam.k, cam.oy / cam.k);
        let step = nice_step(wx1 - wx0, 10.0);
        let dec = (-(step.log10() + 1e-9).floor()).max(0.0) as usize;
        let u = self.scale;
        let mut labels = Vec::new();
        let mut x = (wx0 / step).ceil() * step;
        while x <= wx1 {
            let p = cam.px([x, 0.0])[0].round();
            self.rect_px(p, 0.0, p + u.max(1.0), h, color::GRID);
            labels.push((format!("{x:.dec$}"), p + 2.0 * u, h - 4.0 * u));
            x += step;
        }
        let mut y = (wy0 / step).ceil() * step;
        while y <= wy1 {
            let p = cam.px([0.0, y])[1].round();
            self.rect_px(0.0, p, w, p + u.max(1.0), color::GRID);
            labels.push((format!("{y:.dec$}"), 3.0 * u, p - 2.0 * u));
            y += step;
        }
        for (s, lx, ly) in labels {
            self.text(&s, lx, ly, 10.0 * u, color::GRID_TEXT);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Bounds, Geometry, Scene, State};
    use aeroarm_core::planar::{kinematics, Coords};

    fn close(a: Rgba, b: Rgba, tol: i32) -> bool {
        (0..3).all(|k| (a[k] as i32 - b[k] as i32).abs() <= tol)
    }

    #[test]
    fn the_effector_and_the_wall_are_painted_where_the_camera_puts_them() {
        let g = Geometry { r: 0.15, h: 0.0, c: 0.2, wall_x: Some(1.1), thrust_max: 30.0, flap_max: 3.0, max_fc: 0.6 };
        let b = Bounds { x0: 0.2, x1: 1.4, y0: 0.6, y1: 1.6 };
        let sc = Scene::new(g, b);
        let mut s = State {
            x: 0.8,
            y: 1.05,
            theta: 0.05,
            d_m: 0.0,
            d_e: 0.1,
            x_ref: 0.75,
            y_ref: 1.3,
            thrust: 18.0,
            flap: 0.5,
            f_c: 0.0,
            contact: false,
        };
        let cam = Camera::fit(&b, 640.0, 360.0);
        let pe = kinematics::p_e(&Coords::new(s.x, s.y, s.theta, s.d_m, s.d_e), g.r, g.h);
        // a few pixels inside the pad (behind its face at O_e) and inside the wall
        let inside = [pe.x - 0.006 * s.theta.cos(), pe.y - 0.006 * s.theta.sin()];
        let pad_px = cam.px(inside);
        let wall_px = cam.px([1.1 + 0.1, 0.7]);
        for (contact, pad) in [(false, color::EFFECTOR), (true, color::CONTACT)] {
            s.contact = contact;
            let mut cv = Canvas::new(640, 360, 1.0).unwrap();
            cv.clear(color::BG);
            cv.draw(&sc.display_list(&s, None), &cam);
            let at = |p: [f64; 2]| cv.pixel(p[0].round() as u32, p[1].round() as u32).unwrap();
            assert!(close(at(pad_px), pad, 12), "contact {contact}: pad pixel {:?}", at(pad_px));
            let wall = at(wall_px);
            // the wall fill, or its hatch blended over it: never the background
            assert!(close(wall, color::WALL_FILL, 40) && !close(wall, color::BG, 4), "wall pixel {wall:?}");
            // left of the wall and away from the UAV: background (or the grid-free canvas)
            assert!(close(at(cam.px([0.3, 0.7])), color::BG, 2));
        }
    }

    #[test]
    fn text_is_drawn_from_the_embedded_font() {
        let mut cv = Canvas::new(120, 40, 1.0).unwrap();
        cv.clear(color::WHITE);
        cv.text("t = 1.25 s", 4.0, 28.0, 16.0, color::TEXT);
        let dark = (0..40)
            .flat_map(|y| (0..120).map(move |x| (x, y)))
            .filter(|&(x, y)| cv.pixel(x, y).unwrap()[0] < 128)
            .count();
        assert!(dark > 40, "{dark} dark pixels");
        assert!(cv.text_width("t = 1.25 s", 16.0) > 50.0);
    }
}
