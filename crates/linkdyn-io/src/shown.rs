//! User text quoted back in messages: control characters and bidirectional overrides
//! escaped (an ESC from a value never reaches the terminal raw), and long text cut (a
//! million-element array is not echoed as a 5 MB message).

/// The longest quotation of user text in a message, in characters.
pub const MAX_QUOTED: usize = 200;

/// The longest message, in characters.
pub const MAX_MESSAGE: usize = 4000;

fn unsafe_char(c: char, keep_newline: bool) -> bool {
    (c.is_control() && !(keep_newline && c == '\n'))
        || matches!(c, '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{200E}' | '\u{200F}')
}

/// `text` with its control characters (but the newline, with `keep_newline`) and
/// bidirectional controls escaped (`\u{1b}`), cut to `max` characters with the count of
/// the rest.
pub fn escaped(text: &str, max: usize, keep_newline: bool) -> String {
    let mut out = String::new();
    let total = text.chars().count();
    for c in text.chars().take(max) {
        if unsafe_char(c, keep_newline) {
            out.extend(c.escape_unicode());
        } else {
            out.push(c);
        }
    }
    if total > max {
        out.push_str(&format!("… ({total} characters in all)"));
    }
    out
}

/// A quotation of user text (an argument, a value) for a message.
pub fn quoted(text: &str) -> String {
    escaped(text, MAX_QUOTED, false)
}

/// A message safe to print: escaped (its line breaks kept) and at most [`MAX_MESSAGE`]
/// characters.
pub fn message(text: &str) -> String {
    escaped(text, MAX_MESSAGE, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped_and_long_text_cut() {
        assert_eq!(quoted("a\u{1b}[31mb"), "a\\u{1b}[31mb");
        assert_eq!(quoted("x\u{202e}y\tz"), "x\\u{202e}y\\u{9}z");
        assert_eq!(quoted("line\nnext"), "line\\u{a}next");
        assert_eq!(message("line\nnext\u{7}"), "line\nnext\\u{7}");
        assert_eq!(quoted("énergie"), "énergie");
        let long = "1,".repeat(1000);
        let q = quoted(&long);
        assert!(
            q.ends_with("… (2000 characters in all)") && q.chars().count() < 240,
            "{q}"
        );
    }
}
