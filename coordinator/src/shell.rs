//! Command lines for the user (and for batch scripts) to run.

/// `word` quoted for a POSIX shell where it needs to be.
pub fn quote(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

/// Words joined into one shell command line.
pub fn join<S: AsRef<str>>(words: impl IntoIterator<Item = S>) -> String {
    words
        .into_iter()
        .map(|w| quote(w.as_ref()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// This process's own command line.
pub fn this_command() -> String {
    join(std::env::args_os().map(|a| a.to_string_lossy().into_owned()))
}

#[cfg(test)]
mod tests {
    #[test]
    fn words_are_quoted_only_when_needed() {
        assert_eq!(
            super::join(["gaitfarm", "--out", "a b", "it's"]),
            r"gaitfarm --out 'a b' 'it'\''s'"
        );
    }
}
