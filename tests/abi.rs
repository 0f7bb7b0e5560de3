//! Our declaration of the Spring 106.0 Skirmish AI ABI (`spring-headers/`) against the engine's
//! own headers (Debian's source package, unpacked where `SPRING_SOURCE_DIR` points; `cargo xtask
//! test` sets it).
//!
//! Two independent checks:
//! - libclang parses both sides; every struct must have the same fields, in the same order, with
//!   the same (canonical) types and offsets, and every enum the same constants and values;
//! - `cc` compiles one C program against each side that prints sizeof/alignof of every struct,
//!   offsetof of every field and the ABI's integer macros; the two outputs must be equal.

use clang_sys::*;
use std::collections::BTreeMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The engine's headers that make up the Skirmish AI ABI (relative to rts/).
const ENGINE_HEADERS: &[&str] = &[
    "ExternalAI/Interface/ELevelOfSupport.h",
    "ExternalAI/Interface/SSkirmishAILibrary.h",
    "ExternalAI/Interface/SSkirmishAICallback.h",
    "ExternalAI/Interface/AISEvents.h",
    "ExternalAI/Interface/AISCommands.h",
];
/// The enums whose constants are part of the ABI.
const ENUMS: &[&str] = &[
    "LevelOfSupport",
    "EventTopic",
    "CommandTopic",
    "UnitCommandOptions",
];
/// Integer macros of the ABI.
const MACROS: &[&str] = &["COMMAND_TO_ID_ENGINE", "UNIT_COMMAND_BUILD_NO_FACING"];

#[derive(Debug, PartialEq)]
struct Field {
    name: String,
    ty: String,
    offset_bits: i64,
}

#[derive(Debug, Default)]
struct Struct {
    fields: Vec<Field>,
    size: i64,
    align: i64,
}

/// What one side declares.
#[derive(Debug, Default)]
struct Abi {
    structs: BTreeMap<String, Struct>,
    enums: BTreeMap<String, BTreeMap<String, i64>>,
    /// Exported functions (name -> canonical function type); only our side has them.
    functions: BTreeMap<String, String>,
}

fn engine_interface_dir() -> PathBuf {
    let Some(source) = std::env::var_os("SPRING_SOURCE_DIR") else {
        panic!(
            "SPRING_SOURCE_DIR is not set: it must name the unpacked engine source \
             (spring-106.0+dfsg, made by `cargo xtask setup --engine`); run the tests with `cargo xtask test`"
        );
    };
    let dir = PathBuf::from(source).join("rts");
    let callback = dir.join("ExternalAI/Interface/SSkirmishAICallback.h");
    assert!(
        callback.is_file(),
        "SPRING_SOURCE_DIR does not hold the engine's AI interface headers: {} is missing",
        callback.display()
    );
    dir
}

fn our_headers_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("spring-headers")
}

fn cx_string(s: CXString) -> String {
    // SAFETY: `s` comes from libclang and is disposed of right after copying.
    unsafe {
        let p = clang_getCString(s);
        let text = if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        };
        clang_disposeString(s);
        text
    }
}

fn spelling(cursor: CXCursor) -> String {
    cx_string(unsafe { clang_getCursorSpelling(cursor) })
}

fn type_spelling(ty: CXType) -> String {
    let canonical = unsafe { clang_getCanonicalType(ty) };
    let text = cx_string(unsafe { clang_getTypeSpelling(canonical) });
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn cursor_file(cursor: CXCursor) -> Option<PathBuf> {
    let mut file: CXFile = std::ptr::null_mut();
    unsafe {
        let location = clang_getCursorLocation(cursor);
        clang_getFileLocation(
            location,
            &mut file,
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
        );
    }
    if file.is_null() {
        return None;
    }
    Some(PathBuf::from(cx_string(unsafe { clang_getFileName(file) })))
}

struct Visit<'a> {
    abi: &'a mut Abi,
    under: &'a Path,
}

extern "C" fn visit_top(
    cursor: CXCursor,
    _parent: CXCursor,
    data: CXClientData,
) -> CXChildVisitResult {
    // SAFETY: `data` is the `Visit` that `parse` passed in.
    let visit = unsafe { &mut *(data as *mut Visit) };
    let ours = cursor_file(cursor).is_some_and(|f| f.starts_with(visit.under));
    if !ours {
        return CXChildVisit_Continue;
    }
    let kind = unsafe { clang_getCursorKind(cursor) };
    if kind == CXCursor_StructDecl && unsafe { clang_isCursorDefinition(cursor) } != 0 {
        let ty = unsafe { clang_getCursorType(cursor) };
        let mut s = Struct {
            fields: Vec::new(),
            size: unsafe { clang_Type_getSizeOf(ty) },
            align: unsafe { clang_Type_getAlignOf(ty) },
        };
        unsafe { clang_visitChildren(cursor, visit_field, &mut s as *mut Struct as *mut c_void) };
        visit.abi.structs.insert(spelling(cursor), s);
    } else if kind == CXCursor_EnumDecl {
        let mut constants = BTreeMap::new();
        unsafe {
            clang_visitChildren(
                cursor,
                visit_enum,
                &mut constants as *mut BTreeMap<String, i64> as *mut c_void,
            )
        };
        visit.abi.enums.insert(spelling(cursor), constants);
    } else if kind == CXCursor_FunctionDecl {
        let ty = unsafe { clang_getCursorType(cursor) };
        visit
            .abi
            .functions
            .insert(spelling(cursor), type_spelling(ty));
    }
    CXChildVisit_Continue
}

extern "C" fn visit_field(
    cursor: CXCursor,
    _parent: CXCursor,
    data: CXClientData,
) -> CXChildVisitResult {
    // SAFETY: `data` is the `Struct` being filled.
    let s = unsafe { &mut *(data as *mut Struct) };
    if unsafe { clang_getCursorKind(cursor) } == CXCursor_FieldDecl {
        s.fields.push(Field {
            name: spelling(cursor),
            ty: type_spelling(unsafe { clang_getCursorType(cursor) }),
            offset_bits: unsafe { clang_Cursor_getOffsetOfField(cursor) },
        });
    }
    CXChildVisit_Continue
}

extern "C" fn visit_enum(
    cursor: CXCursor,
    _parent: CXCursor,
    data: CXClientData,
) -> CXChildVisitResult {
    // SAFETY: `data` is the constant map being filled.
    let constants = unsafe { &mut *(data as *mut BTreeMap<String, i64>) };
    if unsafe { clang_getCursorKind(cursor) } == CXCursor_EnumConstantDecl {
        constants.insert(spelling(cursor), unsafe {
            clang_getEnumConstantDeclValue(cursor)
        });
    }
    CXChildVisit_Continue
}

/// Parse `source` (C) with `args`, keeping the declarations made in files under `under`.
fn parse(source: &Path, args: &[String], under: &Path) -> Abi {
    let c_args: Vec<CString> = args
        .iter()
        .map(|a| CString::new(a.as_str()).unwrap())
        .collect();
    let argv: Vec<*const c_char> = c_args.iter().map(|a| a.as_ptr()).collect();
    let file = CString::new(source.to_str().unwrap()).unwrap();
    let mut abi = Abi::default();
    unsafe {
        let index = clang_createIndex(0, 0);
        let unit = clang_parseTranslationUnit(
            index,
            file.as_ptr(),
            argv.as_ptr(),
            argv.len() as i32,
            std::ptr::null_mut(),
            0,
            CXTranslationUnit_None,
        );
        assert!(
            !unit.is_null(),
            "libclang could not parse {}",
            source.display()
        );
        let mut errors = Vec::new();
        for i in 0..clang_getNumDiagnostics(unit) {
            let diagnostic = clang_getDiagnostic(unit, i);
            if clang_getDiagnosticSeverity(diagnostic) >= CXDiagnostic_Error {
                errors.push(cx_string(clang_formatDiagnostic(
                    diagnostic,
                    clang_defaultDiagnosticDisplayOptions(),
                )));
            }
            clang_disposeDiagnostic(diagnostic);
        }
        assert!(
            errors.is_empty(),
            "{} does not compile:\n{}",
            source.display(),
            errors.join("\n")
        );
        let mut visit = Visit {
            abi: &mut abi,
            under,
        };
        clang_visitChildren(
            clang_getTranslationUnitCursor(unit),
            visit_top,
            &mut visit as *mut Visit as *mut c_void,
        );
        clang_disposeTranslationUnit(unit);
        clang_disposeIndex(index);
    }
    abi
}

fn load_libclang() {
    clang_sys::load()
        .unwrap_or_else(|e| panic!("cannot load libclang (Debian: libclang-dev): {e}"));
}

struct Sides {
    _dir: tempfile::TempDir,
    engine_c: PathBuf,
    ours_c: PathBuf,
    engine_args: Vec<String>,
    ours_args: Vec<String>,
    engine_dir: PathBuf,
    ours_dir: PathBuf,
}

/// One C file per side that includes that side's whole declaration.
fn sides() -> Sides {
    let engine_dir = engine_interface_dir();
    let ours_dir = our_headers_dir();
    let dir = tempfile::tempdir().unwrap();
    let engine_c = dir.path().join("engine.c");
    let includes: String = ENGINE_HEADERS
        .iter()
        .map(|h| format!("#include \"{h}\"\n"))
        .collect();
    std::fs::write(&engine_c, includes).unwrap();
    let ours_c = dir.path().join("ours.c");
    std::fs::write(&ours_c, "#include \"spring_ai.h\"\n").unwrap();
    Sides {
        engine_args: vec![
            "-x".into(),
            "c".into(),
            format!("-I{}", engine_dir.display()),
        ],
        ours_args: vec!["-x".into(), "c".into(), format!("-I{}", ours_dir.display())],
        engine_c,
        ours_c,
        engine_dir: engine_dir.join("ExternalAI/Interface"),
        ours_dir,
        _dir: dir,
    }
}

/// The engine's declaration and ours, parsed.
fn parse_both_sides() -> (Abi, Abi) {
    load_libclang();
    let sides = sides();
    let engine = parse(&sides.engine_c, &sides.engine_args, &sides.engine_dir);
    let ours = parse(&sides.ours_c, &sides.ours_args, &sides.ours_dir);
    (engine, ours)
}

/// Every difference between the engine's declaration and ours, in words.
fn differences(engine: &Abi, ours: &Abi) -> Vec<String> {
    let mut out = Vec::new();
    for name in engine
        .structs
        .keys()
        .filter(|n| !ours.structs.contains_key(*n))
    {
        out.push(format!("struct {name}: missing from ours"));
    }
    for name in ours
        .structs
        .keys()
        .filter(|n| !engine.structs.contains_key(*n))
    {
        out.push(format!(
            "struct {name}: ours only, the engine has no such struct"
        ));
    }
    for (name, e) in &engine.structs {
        let Some(o) = ours.structs.get(name) else {
            continue;
        };
        if (e.size, e.align) != (o.size, o.align) {
            out.push(format!(
                "struct {name}: size/align engine {}/{} ours {}/{}",
                e.size, e.align, o.size, o.align
            ));
        }
        if e.fields.len() != o.fields.len() {
            out.push(format!(
                "struct {name}: {} fields in the engine's, {} in ours",
                e.fields.len(),
                o.fields.len()
            ));
        }
        for (i, (ef, of)) in e.fields.iter().zip(&o.fields).enumerate() {
            if ef != of {
                out.push(format!(
                    "struct {name} field #{i}: engine `{} {}` @{} ours `{} {}` @{}",
                    ef.ty, ef.name, ef.offset_bits, of.ty, of.name, of.offset_bits
                ));
            }
        }
    }
    for name in ENUMS {
        match (engine.enums.get(*name), ours.enums.get(*name)) {
            (Some(e), Some(o)) if e == o => {}
            (Some(e), Some(o)) => {
                for (constant, value) in e {
                    if o.get(constant) != Some(value) {
                        out.push(format!(
                            "enum {name}: {constant} = {value} in the engine's, {:?} in ours",
                            o.get(constant)
                        ));
                    }
                }
                for constant in o.keys().filter(|c| !e.contains_key(*c)) {
                    out.push(format!("enum {name}: {constant} is ours only"));
                }
            }
            (e, o) => out.push(format!(
                "enum {name}: engine has it: {}, ours has it: {}",
                e.is_some(),
                o.is_some()
            )),
        }
    }
    out
}

fn assert_no_differences(differences: &[String]) {
    assert!(
        differences.is_empty(),
        "our declaration differs from the engine's in {} places:\n{}",
        differences.len(),
        differences.join("\n")
    );
}

#[test]
fn structs_fields_types_and_enums_match_the_engine() {
    let (engine, ours) = parse_both_sides();

    // The parse found what it should: a test that compares two empty lists proves nothing.
    let callback = &engine.structs["SSkirmishAICallback"];
    assert!(
        callback.fields.len() > 500,
        "only {} callback fields parsed",
        callback.fields.len()
    );
    assert!(
        engine.structs.len() > 100,
        "only {} engine structs parsed",
        engine.structs.len()
    );
    assert_eq!(engine.enums["EventTopic"]["EVENT_UNIT_FINISHED"], 6);
    assert_eq!(engine.enums["CommandTopic"]["COMMAND_UNIT_BUILD"], 35);

    assert_no_differences(&differences(&engine, &ours));
}

#[test]
fn our_exported_functions_have_the_library_table_types() {
    let (engine, ours) = parse_both_sides();
    let library = &engine.structs["SSkirmishAILibrary"];
    assert_eq!(library.fields.len(), 4);
    for field in &library.fields {
        let declared = ours.functions.get(&field.name).unwrap_or_else(|| {
            panic!(
                "spring-headers/ai_library.h declares no function {}",
                field.name
            )
        });
        // The engine's field is a pointer to the function type: `R (*)(args)` against `R (args)`.
        assert_eq!(
            field.ty.replacen("(*)", "", 1).replace("  ", " "),
            *declared,
            "export {}",
            field.name
        );
    }
}

/// A C program that prints sizeof/alignof of every struct, offsetof of every field and the
/// ABI's macros, built with `cc` against one side.
fn layout_report(
    source_includes: &str,
    include_dir: &Path,
    structs: &BTreeMap<String, Struct>,
    work: &Path,
    tag: &str,
) -> String {
    let mut program = String::from("#include <stdio.h>\n#include <stddef.h>\n");
    program.push_str(source_includes);
    program.push_str("int main(void) {\n");
    for (name, s) in structs {
        writeln!(
            program,
            "  printf(\"{name} %zu %zu\\n\", sizeof(struct {name}), _Alignof(struct {name}));"
        )
        .unwrap();
        for f in &s.fields {
            writeln!(
                program,
                "  printf(\"{name}.{0} %zu\\n\", offsetof(struct {name}, {0}));",
                f.name
            )
            .unwrap();
        }
    }
    for m in MACROS {
        writeln!(program, "  printf(\"{m} %d\\n\", (int)({m}));").unwrap();
    }
    program.push_str("  return 0;\n}\n");
    let c_file = work.join(format!("layout_{tag}.c"));
    let exe = work.join(format!("layout_{tag}"));
    std::fs::write(&c_file, program).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&cc)
        .arg("-std=gnu11")
        .arg(format!("-I{}", include_dir.display()))
        .arg(&c_file)
        .arg("-o")
        .arg(&exe)
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler `{cc}`: {e}"));
    assert!(
        built.status.success(),
        "the layout program does not compile against the {tag} headers:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let run = Command::new(&exe).output().unwrap();
    assert!(run.status.success());
    String::from_utf8(run.stdout).unwrap()
}

#[test]
fn sizes_alignments_offsets_and_macros_match_when_compiled_with_cc() {
    load_libclang();
    let sides = sides();
    let engine = parse(&sides.engine_c, &sides.engine_args, &sides.engine_dir);
    let work = tempfile::tempdir().unwrap();
    let engine_includes: String = ENGINE_HEADERS
        .iter()
        .map(|h| format!("#include \"{h}\"\n"))
        .collect();
    let rts = sides.engine_dir.parent().unwrap().parent().unwrap();
    let theirs = layout_report(
        &engine_includes,
        rts,
        &engine.structs,
        work.path(),
        "engine",
    );
    let ours = layout_report(
        "#include \"spring_ai.h\"\n",
        &sides.ours_dir,
        &engine.structs,
        work.path(),
        "ours",
    );
    assert!(
        theirs.lines().count() > 1000,
        "layout report too short:\n{theirs}"
    );
    let differences: Vec<String> = theirs
        .lines()
        .zip(ours.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("engine `{a}`, ours `{b}`"))
        .collect();
    assert_no_differences(&differences);
    assert_eq!(theirs.lines().count(), ours.lines().count());
}
