// SPDX-License-Identifier: MIT OR Apache-2.0
//! The C ABI through real compilers.
//!
//! Builds `libgranbed.a` (`cargo build --release -p granbed-ffi`, once per run), then compiles
//! and runs the C, C++ and Fortran programs of `examples/` and `tests/c_abi/` against it:
//!
//! - the header compiles as C99/C11/C17 and C++11/C++17 with every warning an error;
//! - the header's version macros, the Fortran module's and `gb_version()` match Cargo.toml;
//! - the C `_Static_assert` table (`layout.c`) mirrors the Rust const asserts
//!   (`ffi/src/layout.rs`), covers every field of every header struct, and the Fortran module's
//!   `bind(C)` types have the same sizes and offsets;
//! - the Fortran module mirrors every function, argument, struct field and constant of the
//!   header (names, types, pass-by-value or reference);
//! - the C (under AddressSanitizer and UndefinedBehaviorSanitizer), C++ (same) and Fortran
//!   deposit drivers print exactly the report the Rust API gives, for several scenes;
//! - `bad_input.c` gets the documented status for every bad input, under the sanitizers;
//! - the sweep's CSV matches the Rust API row by row;
//! - the drivers print the golden hash pinned in `kernel/tests/golden.rs` for its scene;
//! - `snapshot.c` saves mid-deposition, restores into fresh memory and continues to the
//!   uninterrupted run's hash (the Rust API's), under the sanitizers;
//! - contact dynamics: the CD drivers (`examples/c/cd.c` under the sanitizers and plain,
//!   `examples/cpp/cd.cpp`, `examples/fortran/cd.f90`) print exactly the report of the Rust API
//!   computed here, and the Rust example `cd` built in debug and in release prints it too;
//!   `cd_bad_input.c` gets the documented status for every bad CD input with the CD state hash
//!   unchanged; `cd_relax.c` relaxes a CA bed to the Rust API's displacements, bit for bit;
//!   `cd_snapshot.c` saves and restores a CD bed after every chunk of a deposition and every
//!   step and ends on the uninterrupted run's hash (the Rust API's), and refuses every damaged,
//!   truncated, forged, wrong-capacity and wrong-kind snapshot with the target unchanged
//!   (`cd_snapshot.rs`);
//! - (ignored, run by `.ci/reliability.sh`) every C program, plain `-O2 -g`, and the Fortran
//!   driver under valgrind's memcheck with zero reports;
//! - the documented link line is the one used here and in `examples/Makefile`, and
//!   `make -C examples test` works.
//!
//! A missing compiler fails the test with the apt package to install (`CC`, `CXX`, `FC`,
//! `MAKE` override the tool names).

use std::collections::BTreeMap;
use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{OnceLock, RwLock, RwLockReadGuard};

use granbed_tests::CdScene;

// CD edge inputs (cd_edge.c) and CD snapshots (cd_snapshot.c), in their own files.
mod cd_edge;
mod cd_snapshot;

/// Flags every C program here is compiled with.
const C_FLAGS: &[&str] = &["-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];
/// Flags of the C++ programs.
const CXX_FLAGS: &[&str] = &["-std=c++17", "-Wall", "-Wextra", "-Wpedantic", "-Werror"];
/// Flags of the Fortran module and programs.
const F_FLAGS: &[&str] = &[
    "-std=f2018",
    "-Wall",
    "-Wextra",
    "-fimplicit-none",
    "-Werror",
];
/// AddressSanitizer + UndefinedBehaviorSanitizer, any report fatal (gcc's runtimes).
const SANITIZE: &[&str] = &[
    "-g",
    "-O1",
    "-fno-omit-frame-pointer",
    "-fsanitize=address,undefined",
    "-fno-sanitize-recover=undefined",
];
/// What follows the archive on the documented link line (docs/c-abi.md, examples/Makefile).
const LINK_FLAGS: &[&str] = &["-Wl,--gc-sections"];
/// The documented C link line, verbatim (docs/c-abi.md).
const DOC_C_LINE: &str = "cc -std=c99 -O2 -I include examples/c/deposit.c \
                          target/release/libgranbed.a -Wl,--gc-sections -o deposit";

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

/// A scratch directory for this test binary's outputs.
fn out(sub: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("c_abi")
        .join(sub);
    fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Runs `cmd`; panics with its command line and output unless it exits 0. Returns stdout.
fn run(cmd: &mut Command) -> String {
    let o = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    if !o.status.success() {
        panic!(
            "{cmd:?} failed ({}):\n--- stdout\n{}\n--- stderr\n{}",
            o.status,
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
    String::from_utf8(o.stdout).expect("utf-8 output")
}

/// The tool named by `var` (or `default`); panics with the apt package to install if missing.
fn tool(var: &str, default: &str, apt: &str) -> String {
    let t = env::var(var).unwrap_or_else(|_| default.to_string());
    match Command::new(&t).arg("--version").output() {
        Ok(o) if o.status.success() => t,
        _ => panic!(
            "`{t}` not found: the C ABI tests need it. Install it with \
             `apt-get install -y --no-install-recommends {apt}` (or set {var} to another tool)."
        ),
    }
}

fn cc() -> String {
    tool("CC", "cc", "gcc")
}
fn cxx() -> String {
    tool("CXX", "c++", "g++")
}
fn fc() -> String {
    tool("FC", "gfortran", "gfortran")
}

/// `target/release/libgranbed.a`, built once per test run by cargo itself.
fn archive() -> &'static Path {
    static A: OnceLock<PathBuf> = OnceLock::new();
    A.get_or_init(|| {
        let cargo = env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let json = run(Command::new(cargo)
            .current_dir(root())
            .args([
                "build",
                "--release",
                "-p",
                "granbed-ffi",
                "--message-format=json",
            ])
            // Do not hand the outer cargo's jobserver to the inner one.
            .env_remove("CARGO_MAKEFLAGS")
            .env_remove("MAKEFLAGS")
            .env_remove("MFLAGS"));
        let path = json
            .lines()
            .filter(|l| l.contains("\"compiler-artifact\"") && l.contains("libgranbed.a"))
            .find_map(|l| {
                let s = &l[l.find("\"filenames\":[\"")? + 14..];
                Some(PathBuf::from(&s[..s.find('"')?]))
            })
            .expect("cargo reported no libgranbed.a");
        assert!(path.is_file(), "{} missing", path.display());
        path
    })
}

/// Held (shared) while a test links against the archive, and exclusively by the Makefile test,
/// whose `cargo build` could otherwise replace the archive under a running link.
static ARCHIVE_USE: RwLock<()> = RwLock::new(());

fn linking() -> RwLockReadGuard<'static, ()> {
    ARCHIVE_USE.read().unwrap_or_else(|e| e.into_inner())
}

fn include() -> PathBuf {
    root().join("include")
}

/// Compiles and links one C or C++ program against the archive with the documented link flags.
fn build(compiler: &str, flags: &[&str], extra: &[&str], src: &Path, exe: &Path) {
    let _shared = linking();
    run(Command::new(compiler)
        .args(flags)
        .args(extra)
        .arg("-I")
        .arg(include())
        .arg(src)
        .arg(archive())
        .args(LINK_FLAGS)
        .arg("-o")
        .arg(exe));
}

/// The Fortran module compiled once: (directory of granbed.mod, object file).
fn fortran_module() -> &'static (PathBuf, PathBuf) {
    static M: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    M.get_or_init(|| {
        let dir = out("fortran");
        let obj = dir.join("granbed_mod.o");
        run(Command::new(fc())
            .args(F_FLAGS)
            .arg("-J")
            .arg(&dir)
            .arg("-c")
            .arg(include().join("granbed.f90"))
            .arg("-o")
            .arg(&obj));
        (dir, obj)
    })
}

/// Compiles and links a Fortran program that uses the module.
fn build_fortran(src: &Path, exe: &Path) {
    let (dir, obj) = fortran_module();
    let _shared = linking();
    run(Command::new(fc())
        .args(F_FLAGS)
        .arg("-I")
        .arg(dir)
        .arg(src)
        .arg(obj)
        .arg(archive())
        .args(LINK_FLAGS)
        .arg("-o")
        .arg(exe));
}

/// Runs a sanitized program: any ASan or UBSan report makes it exit non-zero.
fn run_sanitized(exe: &Path, args: &[&str]) -> String {
    run(Command::new(exe)
        .args(args)
        .env(
            "ASAN_OPTIONS",
            "detect_leaks=1:abort_on_error=0:exitcode=23",
        )
        .env(
            "UBSAN_OPTIONS",
            "print_stacktrace=1:halt_on_error=1:exitcode=24",
        ))
}

fn read(p: impl AsRef<Path>) -> String {
    let p = p.as_ref();
    fs::read_to_string(p).unwrap_or_else(|e| panic!("read {}: {e}", p.display()))
}

fn header() -> String {
    // Build first: build.rs writes the header.
    archive();
    read(include().join("granbed.h"))
}

/// Removes C comments (block and line).
fn strip_c_comments(s: &str) -> String {
    let mut o = String::new();
    let mut rest = s;
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("/*") {
            rest = &r[r.find("*/").map_or(r.len(), |k| k + 2)..];
        } else if let Some(r) = rest.strip_prefix("//") {
            rest = &r[r.find('\n').unwrap_or(r.len())..];
        } else {
            let c = rest.chars().next().unwrap();
            o.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    o
}

/// `#define NAME value` macros of the header.
fn header_defines(h: &str) -> BTreeMap<String, String> {
    h.lines()
        .filter_map(|l| l.strip_prefix("#define "))
        .filter_map(|l| {
            let mut it = l.splitn(2, ' ');
            Some((it.next()?.to_string(), it.next()?.trim().to_string()))
        })
        .collect()
}

/// `GB_*` enum constants of the header: name -> value.
fn header_enum_constants(h: &str) -> BTreeMap<String, i64> {
    strip_c_comments(h)
        .lines()
        .filter_map(|l| {
            let (n, v) = l.trim().trim_end_matches(',').split_once(" = ")?;
            if !n.starts_with("GB_") || n.contains(' ') {
                return None;
            }
            Some((n.to_string(), v.parse().expect("integer enum value")))
        })
        .collect()
}

/// One C function prototype: return type, name, parameters (type, name).
#[derive(Debug)]
struct Proto {
    ret: String,
    name: String,
    params: Vec<(String, String)>,
}

/// Normalises a C type: single spaces, `*` attached (`const struct GbBedDef *`).
fn norm_type(t: &str) -> String {
    let t = t.replace('*', " * ");
    let w: Vec<&str> = t.split_whitespace().collect();
    w.join(" ").replace("* *", "**")
}

/// Every `gb_*` function of the header.
fn header_protos(h: &str) -> Vec<Proto> {
    let code = strip_c_comments(h);
    let start = code.find("extern \"C\" {").expect("extern C block") + 12;
    let body: String = code[start..]
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("GB_MUST_USE", "");
    let mut protos = Vec::new();
    for stmt in body.split(';') {
        let s = stmt.split_whitespace().collect::<Vec<_>>().join(" ");
        let Some(open) = s.find("gb_") else { continue };
        let Some(paren) = s[open..].find('(') else {
            continue;
        };
        let name = s[open..open + paren].to_string();
        let ret = norm_type(&s[..open]);
        let args = &s[open + paren + 1..s.rfind(')').expect("closing paren")];
        let params = if args.trim() == "void" {
            Vec::new()
        } else {
            args.split(',')
                .map(|a| {
                    let a = a.trim();
                    let k = a
                        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .expect("parameter name");
                    (norm_type(&a[..=k]), a[k + 1..].to_string())
                })
                .collect()
        };
        protos.push(Proto { ret, name, params });
    }
    protos
}

/// Fields of every `typedef struct GbX { ... } GbX;` of the header: (C type, name, array length).
fn header_structs(h: &str) -> BTreeMap<String, Vec<(String, String, Option<usize>)>> {
    let code = strip_c_comments(h);
    let mut out = BTreeMap::new();
    let mut rest = code.as_str();
    while let Some(k) = rest.find("typedef struct ") {
        rest = &rest[k + 15..];
        let Some(brace) = rest.find('{') else { break };
        let name = rest[..brace].trim().to_string();
        if name.contains(';') {
            continue; // an opaque typedef
        }
        let end = rest.find('}').expect("struct end");
        let fields = rest[brace + 1..end]
            .split(';')
            .map(str::trim)
            .filter(|f| !f.is_empty())
            .map(|f| {
                let (decl, len) = match f.split_once('[') {
                    Some((d, l)) => (
                        d,
                        Some(l.trim_end_matches(']').parse().expect("array length")),
                    ),
                    None => (f, None),
                };
                let k = decl.rfind(' ').expect("field type");
                (norm_type(&decl[..k]), decl[k + 1..].to_string(), len)
            })
            .collect();
        out.insert(name, fields);
        rest = &rest[end..];
    }
    out
}

/// The Fortran module with comments removed and continuation lines joined.
fn fortran_lines(src: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for raw in src.lines() {
        let l = match raw.find('!') {
            Some(k) if !raw[..k].contains('"') => &raw[..k],
            _ => raw,
        };
        let l = l.trim();
        let l = l.strip_prefix('&').unwrap_or(l).trim();
        if let Some(head) = l.strip_suffix('&') {
            cur.push_str(head.trim());
            cur.push(' ');
        } else {
            cur.push_str(l);
            if !cur.trim().is_empty() {
                lines.push(cur.trim().to_string());
            }
            cur.clear();
        }
    }
    lines
}

/// A Fortran declaration `type-spec, attrs :: a, b(0:7)`.
struct Decl {
    /// Type spec, lower case, no spaces (`integer(c_size_t)`).
    ty: String,
    /// Attributes joined by commas (`value`, `intent(out)`, ...).
    attrs: String,
    /// Declared names with their explicit extent, if any.
    names: Vec<(String, Option<usize>)>,
}

/// One `bind(C)` interface of the module.
struct Interface {
    args: Vec<String>,
    result: String,
    /// Dummy name -> (type spec, attributes).
    decls: BTreeMap<String, (String, String)>,
}

/// Parses a declaration line (None for anything else).
fn fortran_decl(l: &str) -> Option<Decl> {
    let (lhs, names) = l.split_once("::")?;
    let mut parts = lhs.split(',').map(str::trim);
    let ty = parts.next()?.to_lowercase().replace(' ', "");
    let attrs: Vec<String> = parts.map(|p| p.to_lowercase().replace(' ', "")).collect();
    let names = names
        .split(',')
        .map(str::trim)
        .map(|n| match n.split_once('(') {
            Some((n, dims)) => {
                let dims = dims.trim_end_matches(')');
                // Explicit shape `(n)` or `(lo:hi)`; anything else (deferred shape) is None.
                let ext = match dims.split_once(':') {
                    Some((lo, hi)) => match (lo.trim().parse::<i64>(), hi.trim().parse::<i64>()) {
                        (Ok(lo), Ok(hi)) => Some((hi - lo + 1) as usize),
                        _ => None,
                    },
                    None => dims.trim().parse().ok(),
                };
                (n.trim().to_string(), ext)
            }
            None => (n.to_string(), None),
        })
        .collect();
    Some(Decl {
        ty,
        attrs: attrs.join(","),
        names,
    })
}

/// The Fortran spelling of a C parameter (type-spec, attribute), by the module's mapping.
/// `next` is the name of the following parameter: a pointer followed by its length (`cap`,
/// `nbins`) is a buffer, passed as `type(c_ptr), value` so that NULL can be given.
fn fortran_param(c: &str, next: Option<&str>) -> (String, String) {
    let s = |a: &str, b: &str| (a.to_string(), b.to_string());
    let buffer = matches!(next, Some("cap" | "nbins")) && !c.starts_with("const ");
    match c {
        "uint32_t" => s("integer(c_int32_t)", "value"),
        "size_t" => s("integer(c_size_t)", "value"),
        "void *"
        | "const void *"
        | "struct GbBed *"
        | "const struct GbBed *"
        | "struct GbCdBed *"
        | "const struct GbCdBed *" => s("type(c_ptr)", "value"),
        "struct GbBed **" | "struct GbCdBed **" | "const struct GbBed **" => {
            s("type(c_ptr)", "intent(out)")
        }
        "double" => s("real(c_double)", "value"),
        _ if buffer && c.ends_with(" *") => s("type(c_ptr)", "value"),
        "size_t *" => s("integer(c_size_t)", "intent(out)"),
        "uint64_t *" => s("integer(c_int64_t)", "intent(out)"),
        "uint32_t *" => s("integer(c_int32_t)", "intent(out)"),
        _ => {
            if let Some(t) = c
                .strip_prefix("const struct ")
                .and_then(|t| t.strip_suffix(" *"))
            {
                (format!("type({})", t.to_lowercase()), "intent(in)".into())
            } else if let Some(t) = c.strip_prefix("struct ").and_then(|t| t.strip_suffix(" *")) {
                (format!("type({})", t.to_lowercase()), "intent(out)".into())
            } else {
                panic!("no Fortran mapping for the C parameter type `{c}`")
            }
        }
    }
}

/// The Fortran result type of a C return type.
fn fortran_result(c: &str) -> String {
    match c {
        "GbStatus" => "integer(c_int32_t)".into(),
        "const char *" => "type(c_ptr)".into(),
        "size_t" => "integer(c_size_t)".into(),
        _ => match c.strip_prefix("struct ") {
            Some(t) => format!("type({})", t.to_lowercase()),
            None => panic!("no Fortran mapping for the C return type `{c}`"),
        },
    }
}

/// The Fortran component type of a C field type.
fn fortran_field(c: &str) -> String {
    match c {
        "double" => "real(c_double)".into(),
        "uint64_t" => "integer(c_int64_t)".into(),
        "uint32_t" | "int32_t" => "integer(c_int32_t)".into(),
        _ => match c.strip_prefix("struct ") {
            Some(t) => format!("type({})", t.to_lowercase()),
            None => panic!("no Fortran mapping for the C field type `{c}`"),
        },
    }
}

#[test]
fn header_compiles_as_c_and_cpp() {
    header();
    let src = root().join("tests/c_abi/header_only.c");
    let o = out("header");
    for std in ["-std=c99", "-std=c11", "-std=c17"] {
        run(Command::new(cc())
            .args([
                "-x",
                "c",
                std,
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-c",
            ])
            .arg("-I")
            .arg(include())
            .arg(&src)
            .arg("-o")
            .arg(o.join("c.o")));
    }
    for std in ["-std=c++11", "-std=c++17"] {
        run(Command::new(cxx())
            .args([
                "-x",
                "c++",
                std,
                "-Wall",
                "-Wextra",
                "-Wpedantic",
                "-Werror",
                "-c",
            ])
            .arg("-I")
            .arg(include())
            .arg(&src)
            .arg("-o")
            .arg(o.join("cpp.o")));
    }
    let h = header();
    assert!(h.contains("Generated by cbindgen 0.29.4") && h.contains("Do not edit"));
    assert!(h.contains("#ifndef GRANBED_H") && h.contains("extern \"C\" {"));
}

#[test]
fn version_macros_match_cargo_toml() {
    let d = header_defines(&header());
    let v = |k: &str| d.get(k).unwrap_or_else(|| panic!("{k} missing")).clone();
    assert_eq!(v("GB_VERSION_MAJOR"), env!("CARGO_PKG_VERSION_MAJOR"));
    assert_eq!(v("GB_VERSION_MINOR"), env!("CARGO_PKG_VERSION_MINOR"));
    assert_eq!(v("GB_VERSION_PATCH"), env!("CARGO_PKG_VERSION_PATCH"));
    assert_eq!(
        v("GB_VERSION_STRING"),
        format!("\"{}\"", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(
        env!("CARGO_PKG_VERSION"),
        granbed::VERSION,
        "ffi and kernel versions differ"
    );
    // The workspace version is the one in the root Cargo.toml.
    let toml = read(root().join("Cargo.toml"));
    let ws = &toml[toml
        .find("[workspace.package]")
        .expect("[workspace.package]")..];
    let line = ws
        .lines()
        .find(|l| l.starts_with("version"))
        .expect("version");
    assert_eq!(line.split('"').nth(1), Some(env!("CARGO_PKG_VERSION")));
    // The Fortran module carries its own copy.
    let f = fortran_lines(&read(include().join("granbed.f90")));
    for (k, want) in [
        (
            "GB_VERSION_MAJOR",
            env!("CARGO_PKG_VERSION_MAJOR").to_string(),
        ),
        (
            "GB_VERSION_MINOR",
            env!("CARGO_PKG_VERSION_MINOR").to_string(),
        ),
        (
            "GB_VERSION_PATCH",
            env!("CARGO_PKG_VERSION_PATCH").to_string(),
        ),
        (
            "GB_VERSION_STRING",
            format!("\"{}\"", env!("CARGO_PKG_VERSION")),
        ),
    ] {
        let l = f
            .iter()
            .find(|l| l.contains(&format!(":: {k} =")))
            .unwrap_or_else(|| panic!("{k} missing from granbed.f90"));
        assert_eq!(
            l.rsplit("= ").next().unwrap().trim(),
            want,
            "{k} in granbed.f90"
        );
    }
    // gb_version() against the macros: checked at run time by bad_input.c.
}

#[test]
fn layout_tables_agree() {
    // Rust const asserts.
    let rs = read(root().join("ffi/src/layout.rs"));
    let mut rust = Vec::new();
    for l in rs.lines().map(str::trim) {
        for (pre, kind) in [("assert_size!(", "SIZE"), ("assert_offset!(", "OFFSET")] {
            if let Some(a) = l.strip_prefix(pre).and_then(|a| a.strip_suffix(");")) {
                rust.push(format!("{kind}({a})"));
            }
        }
    }
    // C _Static_assert table.
    let c = read(root().join("tests/c_abi/layout.c"));
    let table = &c[c
        .find("#define GB_LAYOUT(SIZE, OFFSET)")
        .expect("GB_LAYOUT")..];
    let table = &table[..table.find("\n\n").expect("end of table")];
    let ctab: Vec<String> = table
        .lines()
        .skip(1)
        .map(|l| l.trim().trim_end_matches('\\').trim().to_string())
        .collect();
    assert_eq!(
        ctab, rust,
        "tests/c_abi/layout.c and ffi/src/layout.rs disagree"
    );
    assert!(rust.len() > 50);
    // Every struct of the header and every field has its line.
    for (name, fields) in header_structs(&header()) {
        assert!(
            rust.iter()
                .any(|l| l.starts_with(&format!("SIZE({name}, "))),
            "no size assert for {name}"
        );
        for (_, f, _) in fields {
            assert!(
                rust.iter()
                    .any(|l| l.starts_with(&format!("OFFSET({name}, {f}, "))),
                "no offset assert for {name}.{f}"
            );
        }
    }
    // Compiled as C11 (the asserts hold) and run; the Fortran types give the same numbers.
    let o = out("layout");
    build(
        &cc(),
        &["-std=c11", "-Wall", "-Wextra", "-Wpedantic", "-Werror"],
        &[],
        &root().join("tests/c_abi/layout.c"),
        &o.join("layout_c"),
    );
    build_fortran(&root().join("tests/c_abi/layout.f90"), &o.join("layout_f"));
    let c_out = run(&mut Command::new(o.join("layout_c")));
    let f_out = run(&mut Command::new(o.join("layout_f")));
    assert_eq!(c_out.lines().count(), rust.len());
    assert_eq!(
        f_out, c_out,
        "Fortran bind(C) types differ from the C structs"
    );
}

#[test]
fn fortran_module_mirrors_header() {
    let h = header();
    let f = fortran_lines(&read(include().join("granbed.f90")));

    // Constants: every GB_* enum value, same number.
    let fconst: BTreeMap<String, i64> = f
        .iter()
        .filter(|l| l.starts_with("integer(c_int32_t), parameter"))
        .filter_map(|l| {
            let (n, v) = l.split_once("::")?.1.split_once('=')?;
            Some((
                n.trim().to_string(),
                v.trim().trim_end_matches("_c_int32_t").parse().ok()?,
            ))
        })
        .collect();
    assert_eq!(
        fconst,
        header_enum_constants(&h),
        "constants of granbed.f90 and granbed.h differ"
    );

    // Structs: same components, same order, same types.
    let structs = header_structs(&h);
    let mut ftypes: BTreeMap<String, Vec<(String, String, Option<usize>)>> = BTreeMap::new();
    let mut cur: Option<String> = None;
    for l in &f {
        if let Some(n) = l.strip_prefix("type, bind(C), public :: ") {
            cur = Some(n.trim().to_string());
            ftypes.insert(n.trim().to_string(), Vec::new());
        } else if l.starts_with("end type") {
            cur = None;
        } else if let (Some(c), Some(d)) = (&cur, fortran_decl(l)) {
            for (n, ext) in d.names {
                ftypes.get_mut(c).unwrap().push((d.ty.clone(), n, ext));
            }
        }
    }
    assert_eq!(
        ftypes.keys().collect::<Vec<_>>(),
        structs.keys().collect::<Vec<_>>(),
        "bind(C) types of granbed.f90 vs structs of granbed.h"
    );
    for (name, fields) in &structs {
        let want: Vec<(String, String, Option<usize>)> = fields
            .iter()
            .map(|(t, n, len)| (fortran_field(t), n.clone(), *len))
            .collect();
        assert_eq!(ftypes[name], want, "components of {name}");
    }

    // Functions: every header function has one interface, same argument names in the same
    // order, each with the mapped type and passing convention, and the mapped result.
    let mut fns: BTreeMap<String, Interface> = BTreeMap::new();
    let mut i = 0;
    while i < f.len() {
        let l = &f[i];
        if l.starts_with("function ") && l.contains("bind(C, name=\"gb_") {
            let name = l[9..l.find('(').unwrap()].trim().to_string();
            let args: Vec<String> = l[l.find('(').unwrap() + 1..l.find(')').unwrap()]
                .split(',')
                .map(|a| a.trim().to_string())
                .filter(|a| !a.is_empty())
                .collect();
            let cname = l
                .split("name=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            assert_eq!(cname, name, "bind(C) name of {name}");
            let res = l
                .split("result(")
                .nth(1)
                .unwrap()
                .split(')')
                .next()
                .unwrap()
                .to_string();
            let mut decls = BTreeMap::new();
            i += 1;
            while !f[i].starts_with("end function") {
                if let Some(d) = fortran_decl(&f[i])
                    && !f[i].starts_with("import")
                {
                    for (n, _) in d.names {
                        decls.insert(n, (d.ty.clone(), d.attrs.clone()));
                    }
                }
                i += 1;
            }
            fns.insert(
                name,
                Interface {
                    args,
                    result: res,
                    decls,
                },
            );
        }
        i += 1;
    }
    let protos = header_protos(&h);
    assert!(
        protos.len() >= 19,
        "parsed only {} prototypes",
        protos.len()
    );
    let names: Vec<&String> = protos
        .iter()
        .map(|p| &p.name)
        .filter(|n| fns.contains_key(*n))
        .collect();
    assert_eq!(
        names.len(),
        protos.len(),
        "functions missing from granbed.f90: {:?}",
        protos
            .iter()
            .map(|p| &p.name)
            .filter(|n| !fns.contains_key(*n))
            .collect::<Vec<_>>()
    );
    assert_eq!(
        fns.len(),
        protos.len(),
        "granbed.f90 has interfaces the header lacks"
    );
    for p in &protos {
        let Interface {
            args,
            result: res,
            decls,
        } = &fns[&p.name];
        let cnames: Vec<&String> = p.params.iter().map(|(_, n)| n).collect();
        assert_eq!(
            args.iter().collect::<Vec<_>>(),
            cnames,
            "arguments of {}",
            p.name
        );
        for (k, (ct, n)) in p.params.iter().enumerate() {
            let next = p.params.get(k + 1).map(|(_, n)| n.as_str());
            let want = fortran_param(ct, next);
            assert_eq!(
                decls.get(n),
                Some(&want),
                "{}: argument `{n}` (C `{ct}`)",
                p.name
            );
        }
        assert_eq!(
            decls.get(res).map(|(t, _)| t.clone()),
            Some(fortran_result(&p.ret)),
            "{}: result (C `{}`)",
            p.name,
            p.ret
        );
    }
}

/// Scenes the drivers run: (theta_c, seed, disks). The first is the default scene.
const SCENES: &[(f64, u64, usize)] = &[
    (30.0, 1, 1000),
    (40.0, 7, 500),
    (0.0, 3, 300),
    (90.0, 2, 400),
];

fn scene_args(s: &(f64, u64, usize)) -> [String; 3] {
    [format!("{}", s.0), s.1.to_string(), s.2.to_string()]
}

#[test]
fn drivers_agree_with_rust() {
    let o = out("drivers");
    let c = o.join("deposit_c");
    let c_plain = o.join("deposit_c_plain");
    let cpp = o.join("deposit_cpp");
    let f = o.join("deposit_f");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("examples/c/deposit.c"),
        &c,
    );
    build(
        &cc(),
        C_FLAGS,
        &["-O2"],
        &root().join("examples/c/deposit.c"),
        &c_plain,
    );
    build(
        &cxx(),
        CXX_FLAGS,
        SANITIZE,
        &root().join("examples/cpp/deposit.cpp"),
        &cpp,
    );
    build_fortran(&root().join("examples/fortran/deposit.f90"), &f);
    for s in SCENES {
        let want = granbed_tests::report(s.0, s.1, s.2);
        let a = scene_args(s);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        assert_eq!(
            run_sanitized(&c, &a),
            want,
            "C driver (ASan/UBSan), scene {s:?}"
        );
        assert_eq!(
            run(Command::new(&c_plain).args(&a)),
            want,
            "C driver (-O2), scene {s:?}"
        );
        assert_eq!(
            run_sanitized(&cpp, &a),
            want,
            "C++ driver (ASan/UBSan), scene {s:?}"
        );
        assert_eq!(
            run(Command::new(&f).args(&a)),
            want,
            "Fortran driver, scene {s:?}"
        );
    }
    // The default scene with no arguments is the first one.
    assert_eq!(
        run(&mut Command::new(&c_plain)),
        granbed_tests::report(30.0, 1, 1000)
    );
    assert_eq!(
        run(&mut Command::new(&f)),
        granbed_tests::report(30.0, 1, 1000)
    );
}

#[test]
fn c_bad_input_under_sanitizers() {
    let o = out("bad_input");
    let exe = o.join("bad_input");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/bad_input.c"),
        &exe,
    );
    let text = run_sanitized(&exe, &[]);
    let last = text.lines().last().unwrap_or_default();
    let n: usize = last
        .strip_prefix("bad_input: ")
        .and_then(|l| l.strip_suffix(" cases passed"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("unexpected end of output: {last}"));
    assert_eq!(n, text.lines().filter(|l| l.starts_with("ok ")).count());
    assert!(n >= 150, "only {n} cases ran");
    // Each status the ABI defines (but the reserved ones) is produced at least once.
    let h = header_enum_constants(&header());
    for (name, _) in h.iter().filter(|(n, _)| n.starts_with("GB_STATUS_")) {
        let reserved = [
            // Contact-dynamics statuses: produced by cd_bad_input.c (cd_bad_input_under_sanitizers).
            "GB_STATUS_WRONG_KIND",
            "GB_STATUS_CONTACT_CAPACITY_EXCEEDED",
            "GB_STATUS_UNSUPPORTED",
            "GB_STATUS_PANIC",
            "GB_STATUS_STORAGE_TOO_SMALL",
            "GB_STATUS_BAND_EMPTY",
            // A bug indicator of validation builds: no input can produce it.
            "GB_STATUS_INVARIANT",
        ];
        if !reserved.contains(&name.as_str()) {
            assert!(
                text.contains(&format!("-> {name}\n")),
                "no bad-input case returns {name}"
            );
        }
    }
}

#[test]
fn sweep_csv_matches_rust() {
    let o = out("sweep");
    let exe = o.join("sweep");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("examples/c/sweep.c"),
        &exe,
    );
    let csv = o.join("sweep.csv");
    let _ = fs::remove_file(&csv);
    let args = [
        "-o",
        csv.to_str().unwrap(),
        "-n",
        "250",
        "-s",
        "2",
        "15",
        "75",
        "30",
    ];
    assert_eq!(
        run_sanitized(&exe, &args),
        "",
        "sweep printed to stdout with -o"
    );
    let text = read(&csv);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("theta_c,seed,deposited,contacts,rho,z,z_bulk,anisotropy,theta_f,h_mean,hash")
    );
    let mut want = Vec::new();
    for theta in [15.0, 45.0, 75.0] {
        for seed in 1..=2 {
            want.push(granbed_tests::sweep_row(theta, seed, 250));
        }
    }
    assert_eq!(lines.map(String::from).collect::<Vec<_>>(), want);
    // Without -o it writes the same CSV to stdout.
    assert_eq!(run_sanitized(&exe, &args[2..]), text);
}

#[test]
fn link_line_is_documented_and_used() {
    let doc = read(root().join("docs/c-abi.md"));
    assert!(
        doc.contains(DOC_C_LINE),
        "docs/c-abi.md lacks the C link line `{DOC_C_LINE}`"
    );
    let mk = read(root().join("examples/Makefile"));
    let flags = mk
        .lines()
        .find_map(|l| l.strip_prefix("GB_LDFLAGS :="))
        .expect("GB_LDFLAGS in examples/Makefile");
    assert_eq!(flags.split_whitespace().collect::<Vec<_>>(), LINK_FLAGS);
    // The documented line, run as written from the workspace root (with `cc` as documented).
    archive();
    let o = out("docline");
    let mut words = DOC_C_LINE.split_whitespace();
    let compiler = words.next().unwrap();
    assert_eq!(compiler, "cc");
    let args: Vec<String> = words
        // The output goes to scratch; the archive is wherever cargo put it (CARGO_TARGET_DIR).
        .map(|w| match w {
            "deposit" => o.join("deposit").display().to_string(),
            "target/release/libgranbed.a" => archive().display().to_string(),
            _ => w.to_string(),
        })
        .collect();
    {
        let _shared = linking();
        run(Command::new(cc()).current_dir(root()).args(&args));
    }
    assert_eq!(
        run(&mut Command::new(o.join("deposit"))),
        granbed_tests::report(30.0, 1, 1000)
    );
}

#[test]
fn makefile_builds_and_runs() {
    archive();
    let make = tool("MAKE", "make", "make");
    // Needs the three compilers; report a missing one by its package, not as a make error.
    let (c, cpp, f) = (cc(), cxx(), fc());
    let b = out("make");
    let _exclusive = ARCHIVE_USE.write().unwrap_or_else(|e| e.into_inner());
    let text = run(Command::new(make)
        .arg("-C")
        .arg(root().join("examples"))
        .arg("test")
        .arg(format!("BUILD={}", b.display()))
        .arg(format!("CC={c}"))
        .arg(format!("CXX={cpp}"))
        .arg(format!("FC={f}"))
        .env_remove("CARGO_MAKEFLAGS")
        .env_remove("MAKEFLAGS")
        .env_remove("MFLAGS"));
    assert!(text.contains("drivers agree"), "make test output:\n{text}");
}

/// A `pub const NAME: T = value;` of `kernel/tests/golden.rs`, as text (underscores removed).
fn golden_const(name: &str) -> String {
    let text = read(root().join("kernel/tests/golden.rs"));
    let l = text
        .lines()
        .find(|l| l.starts_with(&format!("pub const {name}:")))
        .unwrap_or_else(|| panic!("{name} missing from kernel/tests/golden.rs"));
    l.split('=')
        .nth(1)
        .unwrap()
        .trim()
        .trim_end_matches(';')
        .replace('_', "")
}

/// The golden scene as driver arguments, and its pinned hash line.
fn golden_scene() -> ([String; 3], String) {
    let hash = golden_const("GOLDEN_CA_HASH");
    let hex = hash.strip_prefix("0x").expect("hex hash");
    let hash = u64::from_str_radix(hex, 16).expect("hash");
    let theta: f64 = golden_const("GOLDEN_CA_THETA").parse().expect("theta");
    let seed: u64 = golden_const("GOLDEN_CA_SEED").parse().expect("seed");
    let disks: usize = golden_const("GOLDEN_CA_DISKS").parse().expect("disks");
    (
        scene_args(&(theta, seed, disks)),
        format!("hash=0x{hash:016X}"),
    )
}

#[test]
fn drivers_print_the_golden_hash() {
    let (args, want) = golden_scene();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = out("golden");
    let c = o.join("deposit_c");
    let cpp = o.join("deposit_cpp");
    let f = o.join("deposit_f");
    build(
        &cc(),
        C_FLAGS,
        &["-O2"],
        &root().join("examples/c/deposit.c"),
        &c,
    );
    build(
        &cxx(),
        CXX_FLAGS,
        &["-O2"],
        &root().join("examples/cpp/deposit.cpp"),
        &cpp,
    );
    build_fortran(&root().join("examples/fortran/deposit.f90"), &f);
    for (name, exe) in [("C", &c), ("C++", &cpp), ("Fortran", &f)] {
        let text = run(Command::new(exe).args(&args));
        assert_eq!(
            text.lines().last(),
            Some(want.as_str()),
            "{name} driver, golden scene {args:?}: pinned in kernel/tests/golden.rs"
        );
    }
    // And the Rust API's report of the same scene (what drivers_agree_with_rust compares).
    let rust = run(Command::new(env!("CARGO"))
        .current_dir(root())
        .args([
            "run",
            "-q",
            "--release",
            "-p",
            "granbed-tests",
            "--example",
            "deposit",
            "--",
        ])
        .args(&args)
        .env_remove("CARGO_MAKEFLAGS")
        .env_remove("MAKEFLAGS")
        .env_remove("MFLAGS"));
    assert_eq!(rust.lines().last(), Some(want.as_str()), "Rust API");
}

/// Scene of `snapshot.c`: (theta_c, seed, disks, cut).
const SNAPSHOT_SCENES: &[(f64, u64, usize, usize)] =
    &[(30.0, 1, 600, 250), (35.0, 42, 500, 1), (75.0, 9, 400, 399)];

#[test]
fn c_snapshot_resumes_bit_for_bit() {
    let o = out("snapshot");
    let exe = o.join("snapshot");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/snapshot.c"),
        &exe,
    );
    for &(t, seed, disks, cut) in SNAPSHOT_SCENES {
        let want = granbed_tests::run(t, seed, disks).hash;
        let a = [
            t.to_string(),
            seed.to_string(),
            disks.to_string(),
            cut.to_string(),
        ];
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        assert_eq!(
            run_sanitized(&exe, &a),
            format!("hash=0x{want:016X}\nsnapshot: ok\n"),
            "snapshot.c {a:?}"
        );
    }
}

/// Runs `exe` under valgrind's memcheck: any error or leak exits 9 and fails.
fn run_valgrind(exe: &Path, args: &[&str]) -> String {
    let vg = tool("VALGRIND", "valgrind", "valgrind");
    run(Command::new(vg)
        .args([
            "-q",
            "--error-exitcode=9",
            "--leak-check=full",
            "--errors-for-leak-kinds=all",
        ])
        .arg(exe)
        .args(args))
}

/// The C programs built without sanitizers (`-O2 -g`, valgrind cannot run ASan binaries) and
/// the Fortran driver, under memcheck. Ignored in the default suite (valgrind is not one of its
/// requirements); `.ci/reliability.sh` runs it.
#[test]
#[ignore = "needs valgrind; run by .ci/reliability.sh"]
fn valgrind_reports_nothing() {
    let o = out("valgrind");
    let plain = ["-O2", "-g"];
    let progs = [
        ("deposit_c", "examples/c/deposit.c"),
        ("sweep_c", "examples/c/sweep.c"),
        ("bad_input", "tests/c_abi/bad_input.c"),
        ("snapshot", "tests/c_abi/snapshot.c"),
        ("cd_c", "examples/c/cd.c"),
        ("cd_bad_input", "tests/c_abi/cd_bad_input.c"),
        ("cd_relax", "tests/c_abi/cd_relax.c"),
        ("cd_snapshot", "tests/c_abi/cd_snapshot.c"),
    ];
    for (name, src) in progs {
        build(&cc(), C_FLAGS, &plain, &root().join(src), &o.join(name));
    }
    build(
        &cxx(),
        CXX_FLAGS,
        &plain,
        &root().join("examples/cpp/deposit.cpp"),
        &o.join("deposit_cpp"),
    );
    build_fortran(
        &root().join("examples/fortran/deposit.f90"),
        &o.join("deposit_f"),
    );
    let (golden, want) = golden_scene();
    let golden: Vec<&str> = golden.iter().map(String::as_str).collect();
    for exe in ["deposit_c", "deposit_cpp", "deposit_f"] {
        assert_eq!(
            run_valgrind(&o.join(exe), &[]),
            granbed_tests::report(30.0, 1, 1000),
            "{exe} under valgrind"
        );
        let g = run_valgrind(&o.join(exe), &golden);
        assert_eq!(
            g.lines().last(),
            Some(want.as_str()),
            "{exe} golden under valgrind"
        );
    }
    let csv = run_valgrind(
        &o.join("sweep_c"),
        &["-n", "150", "-s", "2", "0", "90", "45"],
    );
    assert_eq!(csv.lines().count(), 1 + 3 * 2, "sweep rows under valgrind");
    let bad = run_valgrind(&o.join("bad_input"), &[]);
    assert!(
        bad.ends_with(" cases passed\n"),
        "bad_input under valgrind:\n{bad}"
    );
    let snap = run_valgrind(&o.join("snapshot"), &[]);
    assert!(
        snap.ends_with("snapshot: ok\n"),
        "snapshot.c under valgrind:\n{snap}"
    );
    let g = CdScene::GOLDEN;
    assert_eq!(
        run_valgrind(&o.join("cd_c"), &[]),
        granbed_tests::cd_report(&g),
        "cd.c under valgrind"
    );
    let bad = run_valgrind(&o.join("cd_bad_input"), &[]);
    assert!(
        bad.ends_with(" cases passed\n"),
        "cd_bad_input under valgrind:\n{bad}"
    );
    assert_eq!(
        run_valgrind(&o.join("cd_relax"), &[]),
        granbed_tests::cd_relax_report(&g, g.disks),
        "cd_relax.c under valgrind"
    );
    // A small scene: every byte flip compares the whole target block.
    let s = cd_snapshot::VALGRIND_SCENE;
    let a = s.args();
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let text = run_valgrind(&o.join("cd_snapshot"), &a);
    cd_snapshot::check_output(&s, &text);
}

/// `soak.c` (run by hand at 100 000 disks, docs/reliability.md) on a small scene, so that it
/// keeps compiling and agreeing with the Rust API.
#[test]
fn c_soak_small_scene() {
    let o = out("soak");
    let exe = o.join("soak");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/soak.c"),
        &exe,
    );
    let text = run_sanitized(&exe, &["3000", "100", "30", "1"]);
    let want = granbed_tests::run(30.0, 1, 3000).hash;
    let done = text
        .lines()
        .find(|l| l.starts_with("done: "))
        .unwrap_or_else(|| panic!("no summary in:\n{text}"));
    assert!(
        done.contains(&format!("same hash 0x{want:016X}"))
            && done.contains("3 snapshot round trips"),
        "{done}"
    );
}

/// CD scenes the drivers run: the golden one first, then a narrower, steeper one.
const CD_SCENES: &[CdScene] = &[
    CdScene::GOLDEN,
    CdScene {
        width: 6.0,
        theta_c_deg: 60.0,
        seed: 3,
        disks: 12,
        steps: 5,
    },
];

/// Runs the Rust example `cd` (the Rust twin of `examples/c/cd.c`), built in release or in
/// debug (the dev profile: no optimisation, overflow checks on).
fn rust_cd_example(release: bool, args: &[&str]) -> String {
    let mut cmd = Command::new(env!("CARGO"));
    cmd.current_dir(root())
        .args(["run", "-q", "-p", "granbed-tests", "--example", "cd"]);
    if release {
        cmd.arg("--release");
    }
    run(cmd
        .arg("--")
        .args(args)
        .env_remove("CARGO_MAKEFLAGS")
        .env_remove("MAKEFLAGS")
        .env_remove("MFLAGS"))
}

#[test]
fn cd_drivers_agree_with_rust() {
    let o = out("cd_drivers");
    let c = o.join("cd_c");
    let c_plain = o.join("cd_c_plain");
    let cpp = o.join("cd_cpp");
    let f = o.join("cd_f");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("examples/c/cd.c"),
        &c,
    );
    build(
        &cc(),
        C_FLAGS,
        &["-O2"],
        &root().join("examples/c/cd.c"),
        &c_plain,
    );
    build(
        &cxx(),
        CXX_FLAGS,
        SANITIZE,
        &root().join("examples/cpp/cd.cpp"),
        &cpp,
    );
    build_fortran(&root().join("examples/fortran/cd.f90"), &f);
    for s in CD_SCENES {
        // Computed now, by this build of the kernel: the CD solver may change, the agreement
        // may not.
        let want = granbed_tests::cd_report(s);
        assert!(want.contains(&format!("released={}\n", s.disks)), "{want}");
        let a = s.args();
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        assert_eq!(
            run_sanitized(&c, &a),
            want,
            "C CD driver (ASan/UBSan), {s:?}"
        );
        assert_eq!(
            run(Command::new(&c_plain).args(&a)),
            want,
            "C CD driver (-O2), {s:?}"
        );
        assert_eq!(
            run_sanitized(&cpp, &a),
            want,
            "C++ CD driver (ASan/UBSan), {s:?}"
        );
        assert_eq!(
            run(Command::new(&f).args(&a)),
            want,
            "Fortran CD driver, {s:?}"
        );
    }
    // No arguments: the golden scene.
    let golden = granbed_tests::cd_report(&CdScene::GOLDEN);
    assert_eq!(run(&mut Command::new(&c_plain)), golden);
    assert_eq!(run(&mut Command::new(&f)), golden);
    // The Rust API in a debug and a release build of the kernel: the same bits.
    let a = CdScene::GOLDEN.args();
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    assert_eq!(
        rust_cd_example(true, &a),
        golden,
        "Rust example cd, release build"
    );
    assert_eq!(
        rust_cd_example(false, &a),
        golden,
        "Rust example cd, debug build"
    );
}

#[test]
fn cd_bad_input_under_sanitizers() {
    let o = out("cd_bad_input");
    let exe = o.join("cd_bad_input");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/cd_bad_input.c"),
        &exe,
    );
    let text = run_sanitized(&exe, &[]);
    let last = text.lines().last().unwrap_or_default();
    let n: usize = last
        .strip_prefix("cd_bad_input: ")
        .and_then(|l| l.strip_suffix(" cases passed"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("unexpected end of output: {last}"));
    assert_eq!(n, text.lines().filter(|l| l.starts_with("ok ")).count());
    assert!(n >= 200, "only {n} cases ran");
    // Every status a CD call can return for bad input is produced at least once.
    for name in [
        "GB_STATUS_OK",
        "GB_STATUS_NULL_ARGUMENT",
        "GB_STATUS_BUFFER_TOO_SMALL",
        "GB_STATUS_MISALIGNED",
        "GB_STATUS_NOT_INITIALIZED",
        "GB_STATUS_UNINITIALIZED_DEF",
        "GB_STATUS_INVALID_ENUM",
        "GB_STATUS_WRONG_KIND",
        "GB_STATUS_CONTACT_CAPACITY_EXCEEDED",
        "GB_STATUS_NON_FINITE",
        "GB_STATUS_THETA_OUT_OF_RANGE",
        "GB_STATUS_INVALID_ARGUMENT",
        "GB_STATUS_CAPACITY_EXCEEDED",
    ] {
        assert!(
            text.contains(&format!("-> {name}\n")),
            "no CD bad-input case returns {name}"
        );
    }
    // Every gb_cd_* function of the header is called with bad input at least once.
    for p in header_protos(&header()) {
        // The CD snapshot functions' bad input is `cd_snapshot.c`'s (`cd_snapshot.rs`).
        if p.name.starts_with("gb_cd_")
            && !p.name.starts_with("gb_cd_snapshot_")
            && !matches!(p.name.as_str(), "gb_cd_def_default" | "gb_cd_align")
        {
            assert!(
                text.lines()
                    .any(|l| l.starts_with(&format!("ok {}(", p.name))
                        && !l.ends_with("-> GB_STATUS_OK")),
                "{} is never refused in cd_bad_input.c",
                p.name
            );
        }
    }
}

#[test]
fn cd_relax_matches_rust() {
    let o = out("cd_relax");
    let exe = o.join("cd_relax");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/cd_relax.c"),
        &exe,
    );
    for (s, disks) in [(CdScene::GOLDEN, 30), (CD_SCENES[1], 15)] {
        let want = granbed_tests::cd_relax_report(&s, disks);
        let a = s.args();
        let a = [
            a[0].as_str(),
            a[1].as_str(),
            a[2].as_str(),
            &disks.to_string(),
        ];
        let got = run_sanitized(&exe, &a);
        assert_eq!(got, want, "cd_relax.c {a:?}");
        // The relaxation moved something: not an all-zero array.
        let n = s.def().base_count() + disks;
        assert_eq!(got.lines().count(), n + 2);
        assert!(
            got.lines()
                .skip(1)
                .take(n)
                .any(|l| !l.ends_with(" 0000000000000000")),
            "no disk moved: {got}"
        );
    }
}

#[test]
fn c_edge_inputs_under_sanitizers() {
    // Inputs at the edge of validity (issue 6): zero width, capacity 0 and 1, one disk.
    let o = out("edge");
    let exe = o.join("edge");
    build(
        &cc(),
        C_FLAGS,
        SANITIZE,
        &root().join("tests/c_abi/edge.c"),
        &exe,
    );
    let text = run_sanitized(&exe, &[]);
    let last = text.lines().last().unwrap_or_default();
    let n: usize = last
        .strip_prefix("edge: ")
        .and_then(|l| l.strip_suffix(" cases passed"))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("unexpected end of output: {last}"));
    assert_eq!(n, text.lines().filter(|l| l.starts_with("ok ")).count());
    assert!(n >= 30, "only {n} cases ran");
}
