//! Saving and loading learnt tables.
//!
//! A file holds the table, the description of the state encoder it was learnt with and the
//! hyperparameters, under a format version. Two forms:
//! - JSON (readable): `{"format": "braiin-q-table", "version": 1, "body": {...}}`;
//! - postcard (compact): the 8 bytes `BRQTABLE`, the version (u32 LE), the body length (u64 LE),
//!   the postcard body, and a 64-bit FNV-1a checksum of the body (u64 LE).
//!
//! Loading recognises the form by its first bytes, whatever the file's name. Saving writes a
//! temporary file in the same directory, syncs it, renames it over the old one and syncs the
//! directory, so a crash at any point leaves either the old or the new file. The temporary file is
//! created new (never an existing file truncated or followed through a link).
//!
//! Loading reads only regular files, and at most [`MAX_FILE_BYTES`] of them ([`load_bounded`]
//! takes a smaller bound): a path naming a FIFO, a device such as `/dev/zero` or a huge file is an
//! error, never a hang or an exhausted memory.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use serde::{Deserialize, Serialize};

use crate::{EncoderDescription, Hyperparameters, QTable};

/// The file format version this code writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"BRQTABLE";
const JSON_FORMAT: &str = "braiin-q-table";
/// Magic, version, body length.
const HEADER_LEN: usize = 8 + 4 + 8;
const CHECKSUM_LEN: usize = 8;
/// The largest table file [`load`] and [`load_unchecked`] read.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// Everything a table file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedTable {
    pub encoder: EncoderDescription,
    pub hyperparameters: Hyperparameters,
    /// Episodes learnt so far (for the caller's bookkeeping; 0 if unused).
    pub episodes: u64,
    pub table: QTable,
}

impl SavedTable {
    pub fn new(
        encoder: EncoderDescription,
        hyperparameters: Hyperparameters,
        table: QTable,
    ) -> Self {
        SavedTable {
            encoder,
            hyperparameters,
            episodes: 0,
            table,
        }
    }

    /// Checks the table matches its own encoder description and holds only finite values.
    pub fn check_consistent(&self) -> Result<(), String> {
        match self.encoder.state_count() {
            Some(n) if n == self.table.state_count() => {}
            n => {
                return Err(format!(
                    "the encoder describes {} states but the table has {}",
                    n.map_or("too many".to_string(), |n| n.to_string()),
                    self.table.state_count()
                ))
            }
        }
        if let Some(i) = self.table.values().iter().position(|v| !v.is_finite()) {
            let a = self.table.action_count();
            return Err(format!(
                "value of state {} action {} is not finite",
                i / a,
                i % a
            ));
        }
        Ok(())
    }
}

/// The two forms of a table file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Format {
    Json,
    Postcard,
}

impl Format {
    /// The form a file name asks for: `.json` is JSON, `.postcard` and `.bin` are postcard.
    pub fn from_path(path: &Path) -> Result<Format, PersistError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("json") => Ok(Format::Json),
            Some("postcard") | Some("bin") => Ok(Format::Postcard),
            _ => Err(PersistError::UnknownFormat {
                path: path.to_owned(),
            }),
        }
    }
}

/// Why a table could not be saved or loaded.
#[derive(Debug, thiserror::Error)]
pub enum PersistError {
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("{}: unknown table file extension (use .json, .postcard or .bin)", path.display())]
    UnknownFormat { path: PathBuf },
    #[error("{}: truncated table file: {got} bytes where {expected} were expected", path.display())]
    Truncated {
        path: PathBuf,
        expected: u64,
        got: u64,
    },
    #[error("{}: corrupt table file: {reason}", path.display())]
    Corrupt { path: PathBuf, reason: String },
    #[error("{}: table file version {found}, this build reads version {supported}", path.display())]
    WrongVersion {
        path: PathBuf,
        found: u32,
        supported: u32,
    },
    #[error("{}: the table does not fit: {reason}", path.display())]
    Mismatch { path: PathBuf, reason: String },
    #[error("{}: refusing to save: {reason}", path.display())]
    Invalid { path: PathBuf, reason: String },
}

impl PersistError {
    fn io(path: &Path, source: io::Error) -> Self {
        PersistError::Io {
            path: path.to_owned(),
            source,
        }
    }

    fn corrupt(path: &Path, reason: impl Into<String>) -> Self {
        PersistError::Corrupt {
            path: path.to_owned(),
            reason: reason.into(),
        }
    }

    /// The file exists but its content is unusable (as opposed to an I/O failure).
    pub fn is_bad_content(&self) -> bool {
        matches!(
            self,
            PersistError::Truncated { .. }
                | PersistError::Corrupt { .. }
                | PersistError::WrongVersion { .. }
                | PersistError::Mismatch { .. }
        )
    }
}

#[derive(Serialize)]
struct JsonOut<'a> {
    format: &'a str,
    version: u32,
    body: &'a SavedTable,
}

#[derive(Deserialize)]
struct JsonHeader {
    format: String,
    version: u32,
}

#[derive(Deserialize)]
struct JsonIn {
    body: SavedTable,
}

/// The bytes of a table file in `format`.
pub fn to_bytes(saved: &SavedTable, format: Format) -> Result<Vec<u8>, String> {
    saved.check_consistent()?;
    match format {
        Format::Json => {
            let out = JsonOut {
                format: JSON_FORMAT,
                version: FORMAT_VERSION,
                body: saved,
            };
            serde_json::to_vec_pretty(&out).map_err(|e| e.to_string())
        }
        Format::Postcard => {
            let body = postcard::to_stdvec(saved).map_err(|e| e.to_string())?;
            let mut bytes = Vec::with_capacity(HEADER_LEN + body.len() + CHECKSUM_LEN);
            bytes.extend_from_slice(MAGIC);
            bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
            bytes.extend_from_slice(&(body.len() as u64).to_le_bytes());
            bytes.extend_from_slice(&body);
            bytes.extend_from_slice(&fnv1a(&body).to_le_bytes());
            Ok(bytes)
        }
    }
}

/// Reads a table file's bytes (either form); `path` only names the file in errors.
pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<SavedTable, PersistError> {
    let saved = if bytes.starts_with(MAGIC) {
        from_postcard(bytes, path)?
    } else {
        from_json(bytes, path)?
    };
    saved
        .check_consistent()
        .map_err(|r| PersistError::corrupt(path, r))?;
    Ok(saved)
}

fn from_postcard(bytes: &[u8], path: &Path) -> Result<SavedTable, PersistError> {
    if bytes.len() < HEADER_LEN {
        return Err(PersistError::Truncated {
            path: path.to_owned(),
            expected: HEADER_LEN as u64,
            got: bytes.len() as u64,
        });
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(PersistError::WrongVersion {
            path: path.to_owned(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let body_len = u64::from_le_bytes(bytes[12..20].try_into().expect("8 bytes"));
    let expected = (HEADER_LEN as u64)
        .saturating_add(body_len)
        .saturating_add(CHECKSUM_LEN as u64);
    if (bytes.len() as u64) < expected {
        return Err(PersistError::Truncated {
            path: path.to_owned(),
            expected,
            got: bytes.len() as u64,
        });
    }
    if (bytes.len() as u64) > expected {
        return Err(PersistError::corrupt(
            path,
            format!(
                "{} bytes after the end of the table",
                bytes.len() as u64 - expected
            ),
        ));
    }
    let body = &bytes[HEADER_LEN..HEADER_LEN + body_len as usize];
    let stored = u64::from_le_bytes(
        bytes[bytes.len() - CHECKSUM_LEN..]
            .try_into()
            .expect("8 bytes"),
    );
    if fnv1a(body) != stored {
        return Err(PersistError::corrupt(path, "checksum mismatch"));
    }
    postcard::from_bytes(body).map_err(|e| PersistError::corrupt(path, e.to_string()))
}

fn from_json(bytes: &[u8], path: &Path) -> Result<SavedTable, PersistError> {
    let header: JsonHeader =
        serde_json::from_slice(bytes).map_err(|e| json_error(path, bytes, e))?;
    if header.format != JSON_FORMAT {
        return Err(PersistError::corrupt(
            path,
            format!("not a table file (format `{}`)", header.format),
        ));
    }
    if header.version != FORMAT_VERSION {
        return Err(PersistError::WrongVersion {
            path: path.to_owned(),
            found: header.version,
            supported: FORMAT_VERSION,
        });
    }
    let file: JsonIn = serde_json::from_slice(bytes).map_err(|e| json_error(path, bytes, e))?;
    Ok(file.body)
}

fn json_error(path: &Path, bytes: &[u8], e: serde_json::Error) -> PersistError {
    if e.is_eof() {
        PersistError::Truncated {
            path: path.to_owned(),
            expected: bytes.len() as u64 + 1,
            got: bytes.len() as u64,
        }
    } else {
        PersistError::corrupt(path, e.to_string())
    }
}

/// Saves atomically in the form the file's extension names.
pub fn save(path: &Path, saved: &SavedTable) -> Result<(), PersistError> {
    save_as(path, saved, Format::from_path(path)?)
}

/// Saves atomically in `format`.
pub fn save_as(path: &Path, saved: &SavedTable, format: Format) -> Result<(), PersistError> {
    save_with(path, saved, format, |file, bytes| file.write_all(bytes))
}

/// Saves atomically in `format`, writing the bytes to the temporary file through `write` (which
/// lets a test make the write fail midway).
pub fn save_with(
    path: &Path,
    saved: &SavedTable,
    format: Format,
    write: impl FnOnce(&mut File, &[u8]) -> io::Result<()>,
) -> Result<(), PersistError> {
    let bytes = to_bytes(saved, format).map_err(|reason| PersistError::Invalid {
        path: path.to_owned(),
        reason,
    })?;
    write_atomically(path, &bytes, write).map_err(|e| PersistError::io(path, e))
}

/// Writes `bytes` to a temporary file beside `path`, syncs it, renames it onto `path` and syncs the
/// directory. On failure the temporary file is removed and `path` is untouched.
pub fn write_atomically(
    path: &Path,
    bytes: &[u8],
    write: impl FnOnce(&mut File, &[u8]) -> io::Result<()>,
) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
    let nanos = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let temp = dir.join(format!(
        ".{}.tmp-{}-{nanos}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut file = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)?;
        write(&mut file, bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&temp, path)?;
        sync_dir(&dir)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&temp);
    }
    result
}

#[cfg(unix)]
fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

#[cfg(not(unix))]
fn sync_dir(_dir: &Path) -> io::Result<()> {
    Ok(())
}

/// Reads the regular file at `path`, at most `max` bytes of it: anything else (a directory, a FIFO,
/// a device, a socket) or a longer file is an error. The file is opened without blocking (a FIFO
/// opens at once) and checked through the open handle, so it cannot be swapped in between.
pub fn read_bounded(path: &Path, max: u64) -> io::Result<Vec<u8>> {
    use std::io::Read;
    let mut options = fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    if meta.len() > max {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "{} bytes, more than the {max} a table file may have",
                meta.len()
            ),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow while we read it: never more than `max` bytes.
    file.take(max.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!("more than the {max} bytes a table file may have"),
        ));
    }
    Ok(bytes)
}

/// Loads a table file without checking what it was learnt for (e.g. for a viewer).
pub fn load_unchecked(path: &Path) -> Result<SavedTable, PersistError> {
    load_unchecked_bounded(path, MAX_FILE_BYTES)
}

fn load_unchecked_bounded(path: &Path, max: u64) -> Result<SavedTable, PersistError> {
    let bytes = read_bounded(path, max).map_err(|e| PersistError::io(path, e))?;
    from_bytes(&bytes, path)
}

/// Loads a table file and checks it was learnt with `encoder` and `actions` actions.
pub fn load(
    path: &Path,
    encoder: &EncoderDescription,
    actions: usize,
) -> Result<SavedTable, PersistError> {
    load_bounded(path, encoder, actions, MAX_FILE_BYTES)
}

/// [`load`] of a file of at most `max` bytes.
pub fn load_bounded(
    path: &Path,
    encoder: &EncoderDescription,
    actions: usize,
    max: u64,
) -> Result<SavedTable, PersistError> {
    let saved = load_unchecked_bounded(path, max)?;
    check_fits(&saved, path, encoder, actions)?;
    Ok(saved)
}

/// Checks a loaded table was learnt with `encoder` and `actions` actions (`path` names it in the
/// error).
pub fn check_fits(
    saved: &SavedTable,
    path: &Path,
    encoder: &EncoderDescription,
    actions: usize,
) -> Result<(), PersistError> {
    let mismatch = |reason: String| PersistError::Mismatch {
        path: path.to_owned(),
        reason,
    };
    if saved.encoder != *encoder {
        return Err(mismatch(describe_difference(&saved.encoder, encoder)));
    }
    if saved.table.action_count() != actions {
        return Err(mismatch(format!(
            "the table has {} actions, {actions} expected",
            saved.table.action_count()
        )));
    }
    Ok(())
}

fn describe_difference(found: &EncoderDescription, expected: &EncoderDescription) -> String {
    let list = |d: &EncoderDescription| {
        d.variables
            .iter()
            .map(|v| format!("{}:{}", v.name, v.size))
            .collect::<Vec<_>>()
            .join(" x ")
    };
    format!(
        "learnt for `{}` ({}), expected `{}` ({})",
        found.name,
        list(found),
        expected.name,
        list(expected)
    )
}

/// How [`load_or_fresh`] came by its table.
#[derive(Debug)]
pub enum LoadOutcome {
    /// The file was loaded.
    Loaded,
    /// There was no file; the table is fresh.
    Missing,
    /// The file was unusable; it was renamed to `kept_at` and the table is fresh.
    Replaced {
        reason: PersistError,
        kept_at: PathBuf,
    },
}

/// Loads the table at `path`, or starts from `fresh()` when there is none or it is unusable. An
/// unusable file (corrupt, truncated, another version, learnt for another state space) is renamed
/// aside to `<name>.corrupt-<unix time>` (never overwritten, never deleted) and the reason returned
/// for the caller to log. I/O errors other than a missing file are returned as errors.
pub fn load_or_fresh(
    path: &Path,
    encoder: &EncoderDescription,
    actions: usize,
    fresh: impl FnOnce() -> SavedTable,
) -> Result<(SavedTable, LoadOutcome), PersistError> {
    match load(path, encoder, actions) {
        Ok(saved) => Ok((saved, LoadOutcome::Loaded)),
        Err(PersistError::Io { source, .. }) if source.kind() == io::ErrorKind::NotFound => {
            Ok((fresh(), LoadOutcome::Missing))
        }
        Err(reason) if reason.is_bad_content() => {
            let kept_at = move_aside(path).map_err(|e| PersistError::io(path, e))?;
            Ok((fresh(), LoadOutcome::Replaced { reason, kept_at }))
        }
        Err(e) => Err(e),
    }
}

/// Renames `path` to a free `<name>.corrupt-<unix time>[-k]` beside it.
fn move_aside(path: &Path) -> io::Result<PathBuf> {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    for k in 0u32.. {
        let aside_name = if k == 0 {
            format!("{name}.corrupt-{secs}")
        } else {
            format!("{name}.corrupt-{secs}-{k}")
        };
        let aside = path.with_file_name(aside_name);
        // hard_link fails if the target exists, so an earlier kept file is never replaced.
        match fs::hard_link(path, &aside) {
            Ok(()) => {
                fs::remove_file(path)?;
                return Ok(aside);
            }
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(_) => {
                // File systems without hard links: check, then rename.
                if aside.exists() {
                    continue;
                }
                fs::rename(path, &aside)?;
                return Ok(aside);
            }
        }
    }
    unreachable!("ran out of names")
}

/// The checksum table files carry (64-bit FNV-1a), for callers that check other files with it.
pub fn checksum(bytes: &[u8]) -> u64 {
    fnv1a(bytes)
}

/// 64-bit FNV-1a: enough to catch flipped or torn bytes (not meant against tampering).
fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= b as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}
