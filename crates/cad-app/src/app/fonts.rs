//! The window's fonts: egui's bundled ones, and after them small cuts of free fonts for the
//! characters the window shows that those lack: the ʻokina (U+02BB, MODIFIER LETTER TURNED
//! COMMA), which Hawaiian words need (paʻu, kaʻo, ʻuwehe), and the icons the built-in file
//! dialog (egui_file) puts before its titles and buttons. See `assets/fonts/README.md` for where
//! each cut comes from and how it is made.

use std::sync::Arc;

/// Name of the ʻokina font in egui's font definitions.
const OKINA_FONT: &str = "dejavu-sans-okina";

/// The fallback fonts, in the order they are tried after egui's own: name and TrueType data.
const FALLBACKS: [(&str, &[u8]); 3] = [
    // DejaVu Sans, Bitstream Vera licence (`assets/fonts/LICENSE-DejaVu.txt`)
    (
        OKINA_FONT,
        include_bytes!("../../../../assets/fonts/dejavu-sans-okina.ttf"),
    ),
    // Noto Emoji as egui ships it, SIL OFL 1.1: 💾 📁 📂 ⬆
    (
        "noto-emoji-file-icons",
        include_bytes!("../../../../assets/fonts/noto-emoji-file-icons.ttf"),
    ),
    // emoji-icon-font as egui ships it, MIT: 🗀 🗋 ⟲
    (
        "emoji-icon-font-file-icons",
        include_bytes!("../../../../assets/fonts/emoji-icon-font-file-icons.ttf"),
    ),
];

/// egui's bundled fonts with [`FALLBACKS`] after them in every family.
pub fn definitions() -> egui::FontDefinitions {
    let mut fonts = egui::FontDefinitions::default();
    for (name, data) in FALLBACKS {
        fonts
            .font_data
            .insert(name.to_owned(), Arc::new(egui::FontData::from_static(data)));
        for family in fonts.families.values_mut() {
            family.push(name.to_owned());
        }
    }
    fonts
}

/// Installs [`definitions`] in `ctx` (they take effect from its next pass).
pub fn install(ctx: &egui::Context) {
    ctx.set_fonts(definitions());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_family_ends_with_the_fallbacks() {
        let fonts = definitions();
        assert!(!fonts.families.is_empty());
        for (family, names) in &fonts.families {
            let tail: Vec<&str> = names[names.len() - 3..]
                .iter()
                .map(String::as_str)
                .collect();
            assert_eq!(tail, FALLBACKS.map(|(n, _)| n), "{family:?}");
        }
    }

    /// Lays out `text` in a context that panics on a missing glyph (as egui_kittest's do).
    fn lay_out(text: &str, with_fallbacks: bool) {
        let ctx = egui::Context::default();
        ctx.set_missing_glyph_policy(egui::epaint::text::MissingGlyphPolicy::Panic);
        if with_fallbacks {
            install(&ctx);
        }
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            ui.label(text);
        });
        output.textures_delta.clear();
    }

    #[test]
    fn the_okina_and_the_file_icons_are_drawn_with_these_fonts_and_missing_without() {
        for text in ["paʻu", "💾", "📁", "📂", "⬆", "🗀", "🗋", "⟲"] {
            lay_out(text, true);
            let bundled_only = std::panic::catch_unwind(|| lay_out(text, false));
            assert!(
                bundled_only.is_err(),
                "egui's bundled fonts alone lack {text}"
            );
        }
    }
}
