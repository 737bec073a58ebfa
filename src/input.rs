//! Reading the program's input files (scenarios, `.surf` terrains) with bounded memory: only
//! regular files are read (a `/dev/zero`, a FIFO or a folder is refused before any read), and
//! never more than a size limit, so no input can make the program allocate without bound.

use std::io::Read;
use std::path::Path;

/// The largest scenario file read (bytes).
pub const SCENARIO_LIMIT: u64 = 1 << 20;
/// The largest `.surf` file read (bytes).
pub const SURF_LIMIT: u64 = 16 << 20;

/// An input file that was not read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("no such file")]
    NotFound,
    #[error("not a regular file (it is {kind}); give the path of a file")]
    NotAFile { kind: &'static str },
    #[error("too large: {size} bytes, more than the {limit} bytes this kind of file may have")]
    TooLarge { size: String, limit: u64 },
    #[error("{0}")]
    Utf8(#[from] tumbleweed_codegen::diagnostic::InvalidUtf8),
    #[error("cannot read it: {0}")]
    Io(#[from] std::io::Error),
}

/// What kind of file `meta` describes, for the refusal of anything but a regular file.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// The regular file at `path`, opened, if it has at most `limit` bytes: for a reader that
/// takes the file piece by piece (a terrain model decoded strip by strip).
pub fn open_bounded(path: &Path, limit: u64) -> Result<(std::fs::File, u64), ReadError> {
    let meta = std::fs::metadata(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => ReadError::NotFound,
        _ => ReadError::Io(e),
    })?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile { kind: kind(&meta) });
    }
    let file = std::fs::File::open(path)?;
    // The file opened may not be the one looked at (a path swapped in between).
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile { kind: kind(&meta) });
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge {
            size: meta.len().to_string(),
            limit,
        });
    }
    Ok((file, meta.len()))
}

/// The bytes of the regular file at `path`, at most `limit` of them.
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let (file, len) = open_bounded(path, limit)?;
    let mut bytes = Vec::with_capacity(len as usize);
    // One byte more than allowed tells a file that grew past the limit.
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge {
            size: "more than that".into(),
            limit,
        });
    }
    Ok(bytes)
}

/// The text of the regular file at `path`, at most `limit` bytes of UTF-8 (else the line and
/// column of the first byte that is not).
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    let bytes = read_bounded(path, limit)?;
    tumbleweed_codegen::diagnostic::utf8_text(&bytes)?;
    Ok(String::from_utf8(bytes).expect("checked to be UTF-8 just above"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endless_and_special_files_are_refused_before_reading() {
        #[cfg(unix)]
        for path in ["/dev/zero", "/dev/urandom"] {
            if Path::new(path).exists() {
                let err = read_bounded(Path::new(path), 10).unwrap_err();
                assert!(matches!(err, ReadError::NotAFile { .. }), "{err}");
            }
        }
        let dir = tempfile::tempdir().unwrap();
        assert!(matches!(
            read_bounded(dir.path(), 10),
            Err(ReadError::NotAFile { kind: "a folder" })
        ));
        let big = dir.path().join("big");
        std::fs::write(&big, [b'a'; 11]).unwrap();
        assert!(matches!(
            read_bounded(&big, 10),
            Err(ReadError::TooLarge { .. })
        ));
        assert_eq!(read_bounded(&big, 11).unwrap().len(), 11);
        let bad = dir.path().join("bad");
        std::fs::write(&bad, b"ok\nab\xffc").unwrap();
        let err = read_text(&bad, 100).unwrap_err();
        assert_eq!(
            err.to_string(),
            "not UTF-8 text: byte 0xFF at line 2, column 3"
        );
    }
}
