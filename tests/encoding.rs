//! Encodings and file kinds (issue 14, row 11): a UTF-8 byte order mark is accepted in specs
//! and CSVs, quoted CSV headers are read, a non-ASCII character is reported with its code
//! point, and the kind of a file is decided by its extension first, then by its content.

use std::path::PathBuf;
use std::process::{Command, Output};

fn tlc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_tlc"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("tlc runs")
}

fn file(name: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tlc-encoding-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch directory");
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("scratch file written");
    p
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_byte_order_mark_and_quoted_headers_are_accepted() {
    let spec = file("bom.tl", b"\xef\xbb\xbfvar x, y; pred A = x < 1; task main = F A;\n");
    let o = tlc(&["stats", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for (name, csv) in [
        ("bom.csv", &b"\xef\xbb\xbfx,y\n0,7\n"[..]),
        ("quoted.csv", b"\"x\",\"y\"\n0,7\n"),
        ("both.csv", b"\xef\xbb\xbf\"x\", \"y\"\r\n\"0\",7\r\n"),
    ] {
        let trace = file(name, csv);
        let o = tlc(&["check", spec.to_str().unwrap(), trace.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(0), "{name}: {}", stderr(&o));
    }
}

#[test]
fn a_non_ascii_character_is_named_by_its_code_point() {
    let spec = file("cyrillic.tl", "var x;\npred \u{410} = x < 1;\n".as_bytes());
    let o = tlc(&["stats", spec.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("unexpected character `\u{410}` (U+0410, a Cyrillic letter)"), "{err}");
    assert!(err.contains("names are ASCII"), "{err}");
    let spec = file("nbsp.tl", "var x;\u{a0}pred A = x < 1;\n".as_bytes());
    let err = stderr(&tlc(&["stats", spec.to_str().unwrap()]));
    assert!(err.contains("(U+00A0, NO-BREAK SPACE)"), "{err}");
}

#[test]
fn the_extension_decides_the_kind_of_file_before_the_content() {
    let empty = file("empty.json", b"");
    let o = tlc(&["stats", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the file is empty, where an artifact (JSON) was expected"));
    // equiv reads a spec (compiled on the fly) as well as an artifact
    let art = file("grid.json", b"");
    let o = tlc(&["compile", "fixtures/specs/grid.tl", "-o", art.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = tlc(&["equiv", "fixtures/specs/grid.tl", art.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("equivalent"));
    let o = tlc(&["equiv", "fixtures/specs/grid.tl#phi2", &format!("{}#phi2", art.display())]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // a `.tl` file is a spec even when it looks like JSON: a spec error, not a JSON one
    let fake = file("fake.tl", b"{\"format\": \"tlc-fsa\"}");
    let err = stderr(&tlc(&["equiv", fake.to_str().unwrap(), art.to_str().unwrap()]));
    assert!(err.contains("fake.tl:1:1") && !err.contains("JSON"), "{err}");
}
