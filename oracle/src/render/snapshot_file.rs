//! An insta snapshot file as `sans review` reads it: the front matter insta writes between
//! `---` lines, then the body (a trajectory report or a tolerance-size report).

use std::path::Path;

/// An insta snapshot's front matter between `---` lines: its description, the line (1-based)
/// its body starts on, and the body.
pub fn front_matter(path: &Path) -> anyhow::Result<(String, u64, String)> {
    let bytes = crate::io::bounded::read(path, crate::io::bounded::SMALL)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        anyhow::anyhow!("{}: not UTF-8 ({e}): expected an insta snapshot", path.display())
    })?;
    let mut parts = text.splitn(3, "---\n");
    let (Some(""), Some(front), Some(body)) = (parts.next(), parts.next(), parts.next()) else {
        anyhow::bail!(
            "{}:1: no front matter between `---` lines: expected an insta snapshot",
            path.display()
        );
    };
    let description = front
        .lines()
        .find_map(|l| l.strip_prefix("description: "))
        .unwrap_or("")
        .trim_matches('"')
        .to_string();
    // The body's first line follows the two `---` lines and the front matter's.
    Ok((description, 3 + front.lines().count() as u64, body.to_string()))
}
