// SPDX-License-Identifier: MIT OR Apache-2.0
//! SVG to PNG with `resvg` (pure Rust: usvg parses, tiny-skia rasterises, fontdb finds the
//! fonts).
//!
//! Fonts: the system fonts are loaded once per process. The figures ask for the generic
//! `sans-serif`; it is mapped to DejaVu Sans when the machine has it (Debian's fonts-dejavu),
//! else to the first family found. resvg's own default sans-serif family is usually not
//! installed, and without a match it silently leaves every label out of the PNG
//! (shared/design/toolchain.md 6f), hence the explicit mapping.

use crate::error::CliError;
use resvg::{tiny_skia, usvg};
use std::sync::{Arc, OnceLock};

/// The font database shared by every conversion, and the family chosen for sans-serif (None
/// when the machine has no font at all: the PNGs then have no text).
fn fonts() -> &'static (Arc<usvg::fontdb::Database>, Option<String>) {
    static DB: OnceLock<(Arc<usvg::fontdb::Database>, Option<String>)> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_system_fonts();
        let families: Vec<String> = db
            .faces()
            .flat_map(|f| f.families.iter().map(|(n, _)| n.clone()))
            .collect();
        let pick = ["DejaVu Sans", "Liberation Sans", "Noto Sans", "FreeSans"]
            .iter()
            .map(|s| s.to_string())
            .find(|f| families.contains(f))
            .or_else(|| families.first().cloned());
        if let Some(f) = &pick {
            db.set_sans_serif_family(f.clone());
        }
        (Arc::new(db), pick)
    })
}

/// The font family the PNGs' text is drawn in (None: no font on this machine).
pub fn font_family() -> Option<&'static str> {
    fonts().1.as_deref()
}

/// Renders an SVG document to PNG bytes at `scale` × its own size, on a white background.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, CliError> {
    let (db, family) = fonts();
    let opt = usvg::Options {
        fontdb: db.clone(),
        font_family: family.clone().unwrap_or_else(|| "sans-serif".into()),
        ..usvg::Options::default()
    };
    let tree =
        usvg::Tree::from_str(svg, &opt).map_err(|e| CliError::runtime(format!("SVG: {e}")))?;
    let size = tree
        .size()
        .to_int_size()
        .scale_by(scale)
        .ok_or_else(|| CliError::runtime("SVG to PNG: empty picture".to_string()))?;
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height())
        .ok_or_else(|| CliError::runtime("SVG to PNG: picture too large".to_string()))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap
        .encode_png()
        .map_err(|e| CliError::runtime(format!("PNG: {e}")))
}
