//! The one word scanner the text importers share (NFF, OBJ, ASCII PLY): runs of bytes between
//! ASCII whitespace, each with its offset, so errors can point at the word.

/// The words of `text` with their byte offsets in it. ASCII whitespace never falls inside a
/// UTF-8 sequence, so for text that came from a `str` the offsets are char boundaries.
pub fn words(text: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < text.len() && text[i].is_ascii_whitespace() {
            i += 1;
        }
        if i == text.len() {
            return None;
        }
        let begin = i;
        while i < text.len() && !text[i].is_ascii_whitespace() {
            i += 1;
        }
        Some((begin, &text[begin..i]))
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn words_and_their_offsets() {
        let got: Vec<_> = super::words(b"  v 1.5\t-2 \r\n").collect();
        assert_eq!(got, [(2, &b"v"[..]), (4, b"1.5"), (8, b"-2")]);
        assert_eq!(super::words(b" \t ").count(), 0);
    }
}
