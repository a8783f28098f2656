//! Every source file of the library and the binary starts with a `//!` that says what it
//! owns, so a newcomer can read the tree file by file.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_source_file_says_what_it_owns() {
    let mut files = Vec::new();
    rust_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut files);
    assert!(files.len() > 60, "{} files", files.len());
    let missing: Vec<String> = files
        .iter()
        .filter(|p| !std::fs::read_to_string(p).unwrap().starts_with("//!"))
        .map(|p| p.display().to_string())
        .collect();
    assert!(missing.is_empty(), "no `//!` at the top of: {missing:?}");
}

/// The source with comments, strings and character literals blanked out (newlines kept), so
/// that braces can be counted.
fn code_only(src: &str) -> String {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if c == b'/' && b.get(i + 1) == Some(&b'*') {
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                if b[i] == b'\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
        } else if c == b'r' && matches!(b.get(i + 1), Some(b'"') | Some(b'#')) {
            // Raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&b'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&b'"') {
                out.push(c as char);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == b'"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&b'#')) {
                    j += 1 + hashes;
                    break;
                }
                if b[j] == b'\n' {
                    out.push('\n');
                }
                j += 1;
            }
            i = j;
        } else if c == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    i += 1;
                }
                if b.get(i) == Some(&b'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            i += 1;
        } else if c == b'\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime ('a).
            let end = if b.get(i + 1) == Some(&b'\\') {
                (i + 2..b.len()).find(|&k| b[k] == b'\'')
            } else if b.get(i + 2) == Some(&b'\'') {
                Some(i + 2)
            } else {
                None
            };
            match end {
                Some(e) => i = e + 1,
                None => {
                    out.push('\'');
                    i += 1;
                }
            }
        } else {
            out.push(c as char);
            i += 1;
        }
    }
    out
}

/// Functions of more than `limit` lines outside test modules, as "file:line name (n lines)",
/// unless the comment above them says why they must be that long (mentions "80 lines").
fn long_functions(path: &Path, limit: usize) -> Vec<String> {
    let src = std::fs::read_to_string(path).unwrap();
    let code = code_only(&src);
    let src_lines: Vec<&str> = src.lines().collect();
    let lines: Vec<&str> = code.lines().collect();
    let mut found = Vec::new();
    let mut n = 0;
    while n < lines.len() {
        let line = lines[n].trim_start();
        if line.starts_with("#[cfg(test)]") {
            break; // test modules close every file that has one
        }
        let is_fn = line.split_whitespace().take(5).any(|w| w == "fn") && !line.trim_end().ends_with(';');
        if !is_fn {
            n += 1;
            continue;
        }
        let name = line
            .split("fn ")
            .nth(1)
            .unwrap_or("")
            .split(['(', '<'])
            .next()
            .unwrap_or("");
        // Find the body's opening brace, then its match.
        let (mut depth, mut opened, mut end) = (0i32, false, n);
        'scan: for (k, l) in lines.iter().enumerate().skip(n) {
            for ch in l.chars() {
                match ch {
                    ';' if !opened => break 'scan,
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => {
                        depth -= 1;
                        if opened && depth == 0 {
                            end = k;
                            break 'scan;
                        }
                    }
                    _ => {}
                }
            }
        }
        if !opened {
            n += 1;
            continue;
        }
        let length = end - n + 1;
        let mut above = String::new();
        let mut k = n;
        while k > 0 && {
            let t = src_lines[k - 1].trim_start();
            t.starts_with("//") || t.starts_with("#[")
        } {
            above.push_str(src_lines[k - 1]);
            k -= 1;
        }
        if length > limit && !above.contains("80 lines") {
            found.push(format!("{}:{} {name} ({length} lines)", path.display(), n + 1));
        }
        // Nested functions are part of their parent's length; carry on after the body.
        n = end + 1;
    }
    found
}

#[test]
fn no_function_is_longer_than_80_lines_without_saying_why() {
    let mut files = Vec::new();
    rust_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"), &mut files);
    files.sort();
    let long: Vec<String> = files
        .iter()
        .filter(|p| !p.ends_with("tests.rs")) // a module of tests, kept beside its code
        .flat_map(|p| long_functions(p, 80))
        .collect();
    assert!(long.is_empty(), "functions over 80 lines:\n{}", long.join("\n"));
}
