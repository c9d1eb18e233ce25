//! A 3 × 5 pixel bitmap font (authored here) for the labels of PNG plots:
//! digits, capital letters (lower case is drawn as capitals) and the
//! punctuation plot labels use; anything else is drawn as `?`.

/// Glyph cell size in font pixels, [width, height].
pub const GLYPH: [usize; 2] = [3, 5];

/// Each glyph's five rows, top to bottom, `#` lit.
const GLYPHS: &[(char, &str)] = &[
    ('0', "### #.# #.# #.# ###"),
    ('1', ".#. ##. .#. .#. ###"),
    ('2', "##. ..# .#. #.. ###"),
    ('3', "##. ..# .#. ..# ##."),
    ('4', "#.# #.# ### ..# ..#"),
    ('5', "### #.. ##. ..# ##."),
    ('6', ".## #.. ### #.# ###"),
    ('7', "### ..# .#. .#. .#."),
    ('8', "### #.# ### #.# ###"),
    ('9', "### #.# ### ..# ##."),
    ('A', ".#. #.# ### #.# #.#"),
    ('B', "##. #.# ##. #.# ##."),
    ('C', ".## #.. #.. #.. .##"),
    ('D', "##. #.# #.# #.# ##."),
    ('E', "### #.. ##. #.. ###"),
    ('F', "### #.. ##. #.. #.."),
    ('G', ".## #.. #.# #.# .##"),
    ('H', "#.# #.# ### #.# #.#"),
    ('I', "### .#. .#. .#. ###"),
    ('J', "..# ..# ..# #.# .#."),
    ('K', "#.# #.# ##. #.# #.#"),
    ('L', "#.. #.. #.. #.. ###"),
    ('M', "#.# ### ### #.# #.#"),
    ('N', "##. #.# #.# #.# #.#"),
    ('O', ".#. #.# #.# #.# .#."),
    ('P', "##. #.# ##. #.. #.."),
    ('Q', ".#. #.# #.# ##. .##"),
    ('R', "##. #.# ##. #.# #.#"),
    ('S', ".## #.. .#. ..# ##."),
    ('T', "### .#. .#. .#. .#."),
    ('U', "#.# #.# #.# #.# ###"),
    ('V', "#.# #.# #.# #.# .#."),
    ('W', "#.# #.# ### ### #.#"),
    ('X', "#.# #.# .#. #.# #.#"),
    ('Y', "#.# #.# .#. .#. .#."),
    ('Z', "### ..# .#. #.. ###"),
    (' ', "... ... ... ... ..."),
    ('.', "... ... ... ... .#."),
    (',', "... ... ... .#. #.."),
    (':', "... .#. ... .#. ..."),
    ('-', "... ... ### ... ..."),
    ('+', "... .#. ### .#. ..."),
    ('=', "... ### ... ### ..."),
    ('_', "... ... ... ... ###"),
    ('/', "..# ..# .#. #.. #.."),
    ('(', ".#. #.. #.. #.. .#."),
    (')', ".#. ..# ..# ..# .#."),
    ('[', "##. #.. #.. #.. ##."),
    (']', ".## ..# ..# ..# .##"),
    ('<', "..# .#. #.. .#. ..#"),
    ('>', "#.. .#. ..# .#. #.."),
    ('%', "#.# ..# .#. #.. #.#"),
    ('\'', ".#. .#. ... ... ..."),
    ('*', "... #.# .#. #.# ..."),
    ('!', ".#. .#. .#. ... .#."),
    ('|', ".#. .#. .#. .#. .#."),
    ('?', "##. ..# .#. ... .#."),
];

/// The rows of `c`'s glyph as bit masks (bit 2 = left column).
pub fn glyph(c: char) -> [u8; 5] {
    let c = match c {
        '×' => 'X',
        '·' | '•' => '.',
        '–' | '—' | '−' => '-',
        '±' => '+',
        c => c.to_ascii_uppercase(),
    };
    let rows = GLYPHS
        .iter()
        .find(|(g, _)| *g == c)
        .or_else(|| GLYPHS.iter().find(|(g, _)| *g == '?'))
        .expect("the font has '?'")
        .1;
    let mut out = [0u8; 5];
    for (r, row) in rows.split(' ').enumerate() {
        for (k, b) in row.bytes().enumerate() {
            if b == b'#' {
                out[r] |= 1 << (2 - k);
            }
        }
    }
    out
}

/// Width in image pixels of `text` drawn at `scale` (one font pixel of
/// space between glyphs).
pub fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    (n * (GLYPH[0] + 1)).saturating_sub(1) * scale
}

/// Call `put(x, y)` for every lit image pixel of `text` with its top-left
/// corner at (`x0`, `y0`), `scale` image pixels per font pixel; `vertical`
/// draws it rotated a quarter turn anticlockwise (reading bottom to top,
/// starting at `y0` and going up).
pub fn draw_text(
    text: &str,
    x0: i64,
    y0: i64,
    scale: usize,
    vertical: bool,
    mut put: impl FnMut(i64, i64),
) {
    let s = scale as i64;
    for (i, c) in text.chars().enumerate() {
        let g = glyph(c);
        let advance = (i * (GLYPH[0] + 1)) as i64 * s;
        for (r, row) in g.iter().enumerate() {
            for k in 0..GLYPH[0] {
                if row & (1 << (2 - k)) == 0 {
                    continue;
                }
                let (u, v) = (advance + k as i64 * s, r as i64 * s);
                for dy in 0..s {
                    for dx in 0..s {
                        let (px, py) = if vertical {
                            (x0 + v + dy, y0 - u - dx)
                        } else {
                            (x0 + u + dx, y0 + v + dy)
                        };
                        put(px, py);
                    }
                }
            }
        }
    }
}
