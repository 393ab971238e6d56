//! Every input file is read through here with a size limit that fits what it should hold,
//! so that a wrong file (a 2 GiB file given as a trajectory, `/dev/zero` as a recording)
//! is refused with its name and the limit instead of exhausting memory. Every input is
//! text: a NUL byte is refused where it is met, which stops a device such as `/dev/zero` at
//! once.

use std::io::Read;
use std::path::Path;

use anyhow::Context as _;

/// A file a person writes: a trajectory, a noise model, a mapping, a manifest, declarations.
pub const SMALL: u64 = 16 << 20;
/// A recording's source, a state trajectory, a sweep part, a truth file.
pub const LARGE: u64 = 4 << 30;

fn shown(limit: u64) -> String {
    match limit {
        l if l >= 1 << 30 => format!("{} GiB", l >> 30),
        l if l >= 1 << 20 => format!("{} MiB", l >> 20),
        l => format!("{l} bytes"),
    }
}

/// `path` opened for reading without waiting for a writer: a FIFO nobody writes into would
/// block `open` for ever; opened non-blocking and then set back to blocking reads, it reads
/// as empty (end of file) when no writer has it open, and as a stream when one does. A
/// regular file or a device is unaffected.
fn open(path: &Path) -> std::io::Result<std::fs::File> {
    use std::os::unix::fs::OpenOptionsExt as _;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32)
        .open(path)?;
    rustix::fs::fcntl_setfl(&file, rustix::fs::OFlags::empty())?;
    Ok(file)
}

/// The bytes of `path`, refused if over `limit` or not text (a NUL byte).
pub fn read(path: &Path, limit: u64) -> anyhow::Result<Vec<u8>> {
    let p = path.display();
    let file = open(path).with_context(|| format!("cannot read {p}"))?;
    let size = file.metadata().ok().filter(|m| m.is_file()).map(|m| m.len());
    if let Some(size) = size {
        anyhow::ensure!(
            size <= limit,
            "{p}: {size} bytes, more than the {} such a file may hold: expected another file",
            shown(limit)
        );
    }
    let mut bytes = Vec::with_capacity(size.unwrap_or(0) as usize);
    let mut chunk = vec![0u8; 1 << 16];
    let mut reader = file.take(limit + 1);
    loop {
        let n = reader.read(&mut chunk).with_context(|| format!("cannot read {p}"))?;
        if n == 0 {
            break;
        }
        if let Some(k) = memchr::memchr(0, &chunk[..n]) {
            anyhow::bail!("{p}: byte {} is NUL: expected a text file", bytes.len() + k + 1);
        }
        bytes.extend_from_slice(&chunk[..n]);
        anyhow::ensure!(
            bytes.len() as u64 <= limit,
            "{p}: more than the {} such a file may hold: expected another file",
            shown(limit)
        );
    }
    Ok(bytes)
}

/// The text of `path` (UTF-8), refused as [`read`] refuses.
pub fn read_to_string(path: &Path, limit: u64) -> anyhow::Result<String> {
    let bytes = read(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        anyhow::anyhow!(
            "{}:{line}: not UTF-8 text (byte {}): expected a text file",
            path.display(),
            at + 1
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fifo_nobody_writes_reads_at_once_as_empty() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("source.csv");
        rustix::fs::mknodat(
            rustix::fs::CWD,
            &fifo,
            rustix::fs::FileType::Fifo,
            rustix::fs::Mode::from_raw_mode(0o600),
            0,
        )
        .unwrap();
        assert_eq!(read(&fifo, SMALL).unwrap(), b"", "no writer: at once, empty");
    }

    #[test]
    fn files_over_their_limit_or_not_text_are_refused_by_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, "a,b\n1,2\n").unwrap();
        assert_eq!(read_to_string(&path, 8).unwrap(), "a,b\n1,2\n");
        let e = read(&path, 7).unwrap_err().to_string();
        assert!(e.contains("t.csv: 8 bytes, more than the 7 bytes such a file may hold"), "{e}");
        std::fs::write(&path, b"a,b\n1,\0\n").unwrap();
        assert!(read(&path, SMALL)
            .unwrap_err()
            .to_string()
            .ends_with("t.csv: byte 7 is NUL: expected a text file"));
        std::fs::write(&path, b"a\nb\xff\n").unwrap();
        assert!(read_to_string(&path, SMALL)
            .unwrap_err()
            .to_string()
            .ends_with("t.csv:2: not UTF-8 text (byte 4): expected a text file"));
        assert!(read(&dir.path().join("none"), SMALL)
            .unwrap_err()
            .to_string()
            .starts_with("cannot read"));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_device_that_never_ends_is_stopped_at_once() {
        let e = read(Path::new("/dev/zero"), LARGE).unwrap_err().to_string();
        assert_eq!(e, "/dev/zero: byte 1 is NUL: expected a text file");
    }
}
