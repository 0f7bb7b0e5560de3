//! Table files: both forms round-trip; bad files are refused with a typed error and kept aside;
//! a save that fails midway leaves the previous file loadable.

use std::fs;
use std::io::{self, Write};
use std::path::Path;

use braiin_learn::persist::{self, FORMAT_VERSION};
use braiin_learn::{
    EncoderDescription, Format, Hyperparameters, LoadOutcome, PersistError, ProductEncoder, QTable,
    SavedTable, UpdateRule, Variable,
};

fn encoder() -> EncoderDescription {
    encoder_with("solar")
}

/// The base-building state space with `energy` as the name of its third variable.
fn encoder_with(energy: &str) -> EncoderDescription {
    ProductEncoder::new(
        "base building",
        [
            Variable::new("labs", 5),
            Variable::new("mex", 20),
            Variable::new(energy, 20),
        ],
    )
    .unwrap()
    .description()
}

fn saved(seed: u64) -> SavedTable {
    let values = (0..6000u64)
        .map(|i| ((i.wrapping_mul(2654435761) ^ seed) % 10007) as f64 / 7.0 - 500.0)
        .collect();
    let hp = Hyperparameters {
        rule: UpdateRule::Smdpq,
        lambda: 0.7,
        time_penalty: 0.2,
        ..Default::default()
    };
    let mut s = SavedTable::new(encoder(), hp, QTable::from_values(2000, 3, values).unwrap());
    s.episodes = 1234 + seed;
    s
}

fn fresh() -> SavedTable {
    SavedTable::new(
        encoder(),
        Hyperparameters::default(),
        QTable::new(2000, 3, 0.0).unwrap(),
    )
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn both_forms_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["q.json", "q.postcard", "q.bin"] {
        let path = dir.path().join(name);
        let original = saved(1);
        persist::save(&path, &original).unwrap();
        assert!(
            persist::load(&path, &encoder(), 3).unwrap() == original,
            "{name}"
        );
        assert!(persist::load_unchecked(&path).unwrap() == original);
    }
    let json = fs::read_to_string(dir.path().join("q.json")).unwrap();
    assert!(json.contains("\"format\": \"braiin-q-table\"") && json.contains("\"mex\""));
    let compact = fs::metadata(dir.path().join("q.postcard")).unwrap().len();
    assert!(
        compact < json.len() as u64 / 2,
        "postcard {compact} bytes, JSON {}",
        json.len()
    );
    // The form is read from the content, whatever the name says.
    persist::save_as(&dir.path().join("other.json"), &saved(2), Format::Postcard).unwrap();
    assert!(persist::load_unchecked(&dir.path().join("other.json")).unwrap() == saved(2));
    assert!(matches!(
        persist::save(&dir.path().join("q.txt"), &saved(1)),
        Err(PersistError::UnknownFormat { .. })
    ));
}

/// Writes `bytes` as the file at `path`, then checks load refuses it with an error `is_expected`
/// accepts, and `load_or_fresh` keeps it aside untouched and starts fresh.
fn check_rejected(path: &Path, bytes: &[u8], is_expected: impl Fn(&PersistError) -> bool) {
    fs::write(path, bytes).unwrap();
    let err = persist::load(path, &encoder(), 3).unwrap_err();
    assert!(is_expected(&err), "unexpected error: {err}");
    let (table, outcome) = persist::load_or_fresh(path, &encoder(), 3, fresh).unwrap();
    assert!(table == fresh());
    match outcome {
        LoadOutcome::Replaced { reason, kept_at } => {
            assert!(is_expected(&reason), "{reason}");
            assert!(
                !path.exists(),
                "the bad file is moved, not left to be overwritten"
            );
            assert!(
                fs::read(&kept_at).unwrap() == bytes,
                "the bad file is kept as it was"
            );
            let kept_name = kept_at.file_name().unwrap().to_string_lossy().into_owned();
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            assert!(
                kept_name.starts_with(&format!("{name}.corrupt-")),
                "{kept_name}"
            );
        }
        other => panic!("expected the file to be replaced, got {other:?}"),
    }
}

#[test]
fn corrupt_files_are_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let good = persist::to_bytes(&saved(3), Format::Postcard).unwrap();
    let mut flipped = good.clone();
    flipped[good.len() / 2] ^= 0x40;
    let path = dir.path().join("q.postcard");
    check_rejected(
        &path,
        &flipped,
        |e| matches!(e, PersistError::Corrupt { reason, .. } if reason.contains("checksum")),
    );
    check_rejected(&path, b"\x00\x01 not a table at all", |e| {
        matches!(e, PersistError::Corrupt { .. })
    });
    let json_path = dir.path().join("q.json");
    check_rejected(
        &json_path,
        b"{\"format\": \"braiin-q-table\", \"version\": 1, \"body\": 17}",
        |e| matches!(e, PersistError::Corrupt { .. }),
    );
    check_rejected(
        &json_path,
        b"{\"format\": \"something else\", \"version\": 1}",
        |e| matches!(e, PersistError::Corrupt { .. }),
    );
    // A table that does not match its own encoder description.
    let mut inconsistent: serde_json::Value =
        serde_json::from_slice(&persist::to_bytes(&saved(3), Format::Json).unwrap()).unwrap();
    inconsistent["body"]["encoder"]["variables"][0]["size"] = 6.into();
    check_rejected(
        &json_path,
        &serde_json::to_vec(&inconsistent).unwrap(),
        |e| matches!(e, PersistError::Corrupt { reason, .. } if reason.contains("states")),
    );
    // Several bad files in a row are all kept.
    assert!(
        files_in(dir.path())
            .iter()
            .filter(|n| n.contains(".corrupt-"))
            .count()
            >= 5
    );
}

#[test]
fn truncated_files_are_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    for format in [Format::Postcard, Format::Json] {
        let good = persist::to_bytes(&saved(4), format).unwrap();
        let path = dir.path().join(format!("q-{format:?}.bin"));
        for cut in [10, good.len() / 2, good.len() - 1] {
            check_rejected(&path, &good[..cut], |e| {
                matches!(e, PersistError::Truncated { .. })
            });
        }
    }
}

#[test]
fn other_versions_are_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = persist::to_bytes(&saved(5), Format::Postcard).unwrap();
    bytes[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    check_rejected(
        &dir.path().join("q.postcard"),
        &bytes,
        |e| matches!(e, PersistError::WrongVersion { found, supported, .. } if *found == FORMAT_VERSION + 1 && *supported == FORMAT_VERSION),
    );
    let json = String::from_utf8(persist::to_bytes(&saved(5), Format::Json).unwrap()).unwrap();
    let newer = json.replacen(
        &format!("\"version\": {FORMAT_VERSION}"),
        "\"version\": 99",
        1,
    );
    assert_ne!(json, newer);
    check_rejected(&dir.path().join("q.json"), newer.as_bytes(), |e| {
        matches!(e, PersistError::WrongVersion { found: 99, .. })
    });
}

#[test]
fn tables_of_another_state_space_are_refused_and_kept() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("q.json");
    let bytes = persist::to_bytes(&saved(6), Format::Json).unwrap();
    fs::write(&path, &bytes).unwrap();
    let other = encoder_with("wind");
    let err = persist::load(&path, &other, 3).unwrap_err();
    assert!(
        matches!(&err, PersistError::Mismatch { reason, .. } if reason.contains("solar") && reason.contains("wind")),
        "{err}"
    );
    let err = persist::load(&path, &encoder(), 4).unwrap_err();
    assert!(
        matches!(&err, PersistError::Mismatch { reason, .. } if reason.contains("3 actions")),
        "{err}"
    );
    let (_, outcome) = persist::load_or_fresh(&path, &encoder(), 4, fresh).unwrap();
    assert!(matches!(
        outcome,
        LoadOutcome::Replaced {
            reason: PersistError::Mismatch { .. },
            ..
        }
    ));
}

#[test]
fn missing_file_starts_fresh_and_good_file_loads() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("q.postcard");
    let (t, outcome) = persist::load_or_fresh(&path, &encoder(), 3, fresh).unwrap();
    assert!(matches!(outcome, LoadOutcome::Missing));
    assert!(t == fresh());
    persist::save(&path, &saved(7)).unwrap();
    let (t, outcome) = persist::load_or_fresh(&path, &encoder(), 3, fresh).unwrap();
    assert!(matches!(outcome, LoadOutcome::Loaded));
    assert!(t == saved(7));
}

/// Writes the first `limit` bytes, then fails like a full disk.
fn fail_after(limit: usize) -> impl FnOnce(&mut fs::File, &[u8]) -> io::Result<()> {
    move |file, bytes| {
        file.write_all(&bytes[..limit.min(bytes.len())])?;
        Err(io::Error::other("no space left on device (simulated)"))
    }
}

#[test]
fn an_interrupted_save_leaves_the_old_file_loadable() {
    let dir = tempfile::tempdir().unwrap();
    for format in [Format::Postcard, Format::Json] {
        let path = dir.path().join(format!("q-{format:?}.bin"));
        persist::save_as(&path, &saved(8), format).unwrap();
        let old_bytes = fs::read(&path).unwrap();
        let new_len = persist::to_bytes(&saved(9), format).unwrap().len();
        for limit in [0, 1, new_len / 3, new_len / 2, new_len - 1, new_len] {
            let err = persist::save_with(&path, &saved(9), format, fail_after(limit)).unwrap_err();
            assert!(matches!(err, PersistError::Io { .. }), "{err}");
            assert!(
                fs::read(&path).unwrap() == old_bytes,
                "failed at byte {limit}"
            );
            assert!(persist::load(&path, &encoder(), 3).unwrap() == saved(8));
        }
        persist::save_as(&path, &saved(9), format).unwrap();
        assert!(persist::load(&path, &encoder(), 3).unwrap() == saved(9));
    }
    // No temporary files are left behind.
    assert_eq!(files_in(dir.path()), vec!["q-Json.bin", "q-Postcard.bin"]);

    // A crash after the temporary file was written but before the rename leaves it lying around;
    // the table file itself is untouched and the next save still works.
    let path = dir.path().join("q-Json.bin");
    fs::write(dir.path().join(".q-Json.bin.tmp-1-2"), b"half a table").unwrap();
    assert!(persist::load(&path, &encoder(), 3).unwrap() == saved(9));
    persist::save_as(&path, &saved(10), Format::Json).unwrap();
    assert!(persist::load(&path, &encoder(), 3).unwrap() == saved(10));
}

#[test]
fn non_finite_values_are_not_saved() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("q.json");
    persist::save(&path, &saved(11)).unwrap();
    let mut bad = saved(12);
    bad.table.set(17, 2, f64::NAN);
    let err = persist::save(&path, &bad).unwrap_err();
    assert!(
        matches!(&err, PersistError::Invalid { reason, .. } if reason.contains("state 17 action 2")),
        "{err}"
    );
    assert!(persist::load(&path, &encoder(), 3).unwrap() == saved(11));
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let dir = tempfile::tempdir().unwrap();
    // A device that never ends and one that is empty: refused, not read.
    for device in ["/dev/zero", "/dev/null"] {
        let e = persist::read_bounded(Path::new(device), 1 << 20).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{device}: {e}");
        assert!(matches!(
            persist::load_unchecked(Path::new(device)),
            Err(PersistError::Io { .. })
        ));
    }
    // A directory.
    assert!(persist::read_bounded(dir.path(), 1 << 20).is_err());
    // A FIFO nobody writes to: refused at once instead of waiting for a writer.
    let fifo = dir.path().join("pipe");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let started = std::time::Instant::now();
        assert!(persist::read_bounded(&fifo, 1 << 20).is_err());
        assert!(started.elapsed().as_secs() < 5);
    }
    // A file over the bound.
    let big = dir.path().join("big.bin");
    fs::write(&big, vec![7u8; 5000]).unwrap();
    assert!(persist::read_bounded(&big, 4999).is_err());
    assert_eq!(persist::read_bounded(&big, 5000).unwrap().len(), 5000);
}
