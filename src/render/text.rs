//! Text of the PNG figures, drawn with the embedded font through ab_glyph
//! directly: plotters' own ab_glyph path rounds every glyph's vertical offset
//! separately (a full stop floats a pixel or two above the line at 15 px),
//! so the PNG backend is wrapped and its text drawn here, with sub-pixel
//! glyph positions on one baseline. Sizes are em sizes in pixels, as in the
//! SVG (`font-size`), and the anchors follow plotters' SVG backend, so both
//! formats lay text out alike.

use std::sync::OnceLock;

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters_backend::FontTransform;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(super::canvas::FONT_BYTES).ok())
        .as_ref()
}

/// The ab_glyph scale of an em size in pixels.
fn scale(f: &FontRef<'_>, px: f64) -> PxScale {
    f.pt_to_px_scale(px as f32)
        .unwrap_or(PxScale::from(px as f32))
}

/// Advance width of `text` at em size `px`, pixels (kerning included).
pub(crate) fn width(text: &str, px: f64) -> Option<f64> {
    let f = font()?;
    let sf = f.as_scaled(scale(f, px));
    let mut w = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            w += sf.kern(p, id);
        }
        w += sf.h_advance(id);
        prev = Some(id);
    }
    Some(w as f64)
}

/// Calls `put(x, y, coverage)` for the pixels of `text` laid out with its
/// anchor at the origin (before rotation).
fn raster(text: &str, px: f64, h: HPos, v: VPos, mut put: impl FnMut(i32, i32, f32)) -> Option<()> {
    let f = font()?;
    let s = scale(f, px);
    let sf = f.as_scaled(s);
    let w = width(text, px)? as f32;
    let x0 = match h {
        HPos::Left => 0.0,
        HPos::Center => -w / 2.0,
        HPos::Right => -w,
    };
    // Baseline offsets of plotters' SVG backend: dy = 0.76em, 0.5ex, -0.5ex.
    let em = px as f32;
    let ex = 0.547 * em;
    let baseline = match v {
        VPos::Top => 0.76 * em,
        VPos::Center => 0.5 * ex,
        VPos::Bottom => -0.5 * ex,
    };
    let mut x = x0;
    let mut prev = None;
    for c in text.chars() {
        let id = sf.glyph_id(c);
        if let Some(p) = prev {
            x += sf.kern(p, id);
        }
        let glyph = id.with_scale_and_position(s, point(x, baseline));
        if let Some(outline) = f.outline_glyph(glyph) {
            let b = outline.px_bounds();
            outline.draw(|gx, gy, cov| {
                put(b.min.x as i32 + gx as i32, b.min.y as i32 + gy as i32, cov);
            });
        }
        x += sf.h_advance(id);
        prev = Some(id);
    }
    Some(())
}

/// A bitmap backend whose text is drawn by [`raster`].
pub(crate) struct GlyphBackend<B: DrawingBackend>(pub B);

impl<B: DrawingBackend> DrawingBackend for GlyphBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let anchor = style.anchor();
        let trans = style.transform();
        let (w, h) = self.get_size();
        let mut result = Ok(());
        raster(
            text,
            style.size(),
            anchor.h_pos,
            anchor.v_pos,
            |x, y, cov| {
                if result.is_err() || cov <= 0.0 {
                    return;
                }
                let (x, y) = match trans {
                    FontTransform::None => (x, y),
                    FontTransform::Rotate90 => (-y, x),
                    FontTransform::Rotate180 => (-x, -y),
                    FontTransform::Rotate270 => (y, -x),
                };
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    result = self.0.draw_pixel(
                        (x, y),
                        BackendColor {
                            alpha: color.alpha * f64::from(cov.min(1.0)),
                            rgb: color.rgb,
                        },
                    );
                }
            },
        )
        .ok_or_else(|| {
            DrawingErrorKind::FontError(Box::new(std::io::Error::other(
                "the embedded font could not be read",
            )))
        })?;
        result
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let w = width(text, style.size()).unwrap_or(0.6 * style.size() * text.len() as f64);
        // Unrotated, as plotters' own estimate is.
        Ok((w.ceil() as u32, style.size().ceil() as u32))
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glyphs_share_one_baseline() {
        // The bottom of '.' and of 'H' sit on the same pixel row.
        let bottom = |s: &str| {
            let mut b = i32::MIN;
            raster(s, 15.0, HPos::Left, VPos::Top, |_, y, c| {
                if c > 0.5 {
                    b = b.max(y);
                }
            })
            .unwrap();
            b
        };
        assert_eq!(bottom("."), bottom("H"));
        assert!(width("48.63", 15.0).unwrap() > width("4", 15.0).unwrap() * 4.0);
    }
}
