//! The crate's modules depend on each other in one direction: parse → check → compile →
//! preflight → loop → backend, with shared data (routine, trajectory) below them and the tools
//! (sweep, calibrate, the CLI) above. This test reads every `crate::…` path in the library's
//! non-test code and fails on a cycle between top-level modules, naming the files that close it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A token of Rust source, with comments, string contents, chars and numbers dropped or kept
/// only as far as the dependency scan needs.
#[derive(Debug, Clone, PartialEq)]
enum Token {
    Ident(String),
    Str(String),
    Punct(char),
}

/// A small Rust lexer: identifiers, punctuation and string literals; comments, char literals,
/// lifetimes and numbers are skipped. Enough to find paths outside comments and strings.
fn lex(text: &str) -> Vec<Token> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c.is_whitespace() {
            i += 1;
        } else if c == '/' && next == Some('/') {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && chars.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('#') || next == Some('"')) && raw_string_at(&chars, i) {
            let mut hashes = 0;
            i += 1;
            while chars[i] == '#' {
                hashes += 1;
                i += 1;
            }
            i += 1; // the opening quote
            let start = i;
            loop {
                if i >= chars.len() {
                    break;
                }
                if chars[i] == '"' && (0..hashes).all(|h| chars.get(i + 1 + h) == Some(&'#')) {
                    tokens.push(Token::Str(chars[start..i].iter().collect()));
                    i += 1 + hashes;
                    break;
                }
                i += 1;
            }
        } else if c == '"' || (c == 'b' && next == Some('"')) {
            i += if c == 'b' { 2 } else { 1 };
            let start = i;
            while i < chars.len() && chars[i] != '"' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            tokens.push(Token::Str(chars[start..i.min(chars.len())].iter().collect()));
            i += 1;
        } else if c == '\'' {
            // A char literal ('x', '\n', '\u{..}') or a lifetime ('a).
            if next == Some('\\') {
                i += 2;
                while i < chars.len() && chars[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if chars.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
                while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
            }
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            tokens.push(Token::Ident(chars[start..i].iter().collect()));
        } else if c.is_ascii_digit() {
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '.') {
                i += 1;
            }
        } else {
            tokens.push(Token::Punct(c));
            i += 1;
        }
    }
    tokens
}

fn raw_string_at(chars: &[char], i: usize) -> bool {
    // `r"…"` or `r#"…"#`, not an identifier that starts with r.
    let before_ok = i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
    let mut j = i + 1;
    while chars.get(j) == Some(&'#') {
        j += 1;
    }
    before_ok && chars.get(j) == Some(&'"')
}

fn ident(tokens: &[Token], at: usize) -> Option<&str> {
    match tokens.get(at) {
        Some(Token::Ident(name)) => Some(name),
        _ => None,
    }
}

fn punct(tokens: &[Token], at: usize, c: char) -> bool {
    tokens.get(at) == Some(&Token::Punct(c))
}

/// The index just past the bracket group opening at `open` (`[`, `(` or `{`).
fn skip_group(tokens: &[Token], open: usize) -> usize {
    let mut depth = 0i32;
    let mut i = open;
    while i < tokens.len() {
        match tokens[i] {
            Token::Punct('[' | '(' | '{') => depth += 1,
            Token::Punct(']' | ')' | '}') => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    tokens.len()
}

/// What one file contributes: the top-level modules its non-test code names, and the files
/// it declares as test-only modules.
struct Scan {
    uses: BTreeSet<String>,
    test_modules: Vec<PathBuf>,
}

fn scan(file: &Path, text: &str) -> Scan {
    let tokens = lex(text);
    let mut uses = BTreeSet::new();
    let mut test_modules = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        // `#[cfg(test)]`, then any further attributes, visibility, and the item it guards.
        if punct(&tokens, i, '#')
            && punct(&tokens, i + 1, '[')
            && ident(&tokens, i + 2) == Some("cfg")
            && punct(&tokens, i + 3, '(')
            && ident(&tokens, i + 4) == Some("test")
            && punct(&tokens, i + 5, ')')
        {
            let mut j = skip_group(&tokens, i + 1);
            let mut path_attr = None;
            while punct(&tokens, j, '#') && punct(&tokens, j + 1, '[') {
                if ident(&tokens, j + 2) == Some("path")
                    && let Some(Token::Str(path)) = tokens.get(j + 4)
                {
                    path_attr = Some(path.clone());
                }
                j = skip_group(&tokens, j + 1);
            }
            if ident(&tokens, j) == Some("pub") {
                j += 1;
                if punct(&tokens, j, '(') {
                    j = skip_group(&tokens, j);
                }
            }
            if ident(&tokens, j) == Some("mod")
                && let Some(name) = ident(&tokens, j + 1)
            {
                if punct(&tokens, j + 2, ';') {
                    test_modules.push(module_file(file, name, path_attr.as_deref()));
                    i = j + 3;
                } else {
                    i = skip_group(&tokens, j + 2);
                }
                continue;
            }
            // Any other test-only item: up to its `;` or through its body.
            while j < tokens.len() && !punct(&tokens, j, ';') && !punct(&tokens, j, '{') {
                j += 1;
            }
            i = if punct(&tokens, j, '{') {
                skip_group(&tokens, j)
            } else {
                j + 1
            };
            continue;
        }
        if ident(&tokens, i) == Some("crate") && punct(&tokens, i + 1, ':') && punct(&tokens, i + 2, ':') {
            if let Some(name) = ident(&tokens, i + 3) {
                uses.insert(name.to_owned());
            } else if punct(&tokens, i + 3, '{') {
                // `crate::{a, b::c}`: the first name of every branch.
                let end = skip_group(&tokens, i + 3);
                let mut expect_name = true;
                let mut depth = 0;
                for token in &tokens[i + 4..end - 1] {
                    match token {
                        Token::Ident(name) if expect_name && depth == 0 => {
                            uses.insert(name.clone());
                            expect_name = false;
                        }
                        Token::Punct('{') => depth += 1,
                        Token::Punct('}') => depth -= 1,
                        Token::Punct(',') if depth == 0 => expect_name = true,
                        _ => {}
                    }
                }
            }
        }
        i += 1;
    }
    Scan { uses, test_modules }
}

/// The file `mod name;` declared in `file` refers to.
fn module_file(file: &Path, name: &str, path_attr: Option<&str>) -> PathBuf {
    let dir = file.parent().unwrap_or(Path::new(""));
    if let Some(path) = path_attr {
        return dir.join(path);
    }
    let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let base = if matches!(stem, "mod" | "lib" | "main") {
        dir.to_path_buf()
    } else {
        dir.join(stem)
    };
    let flat = base.join(format!("{name}.rs"));
    if flat.exists() {
        flat
    } else {
        base.join(name).join("mod.rs")
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("src/ is readable")
        .map(|e| e.expect("a directory entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file under `src/` belongs to (`compile` for `src/compile/dive.rs`).
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let relative = file.strip_prefix(src).ok()?;
    let first = relative.components().next()?.as_os_str().to_str()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    (!matches!(name, "lib" | "main")).then(|| name.to_owned())
}

/// Module → the modules it uses, with the files where each edge comes from.
type Graph = BTreeMap<String, BTreeMap<String, BTreeSet<String>>>;

fn dependency_graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let scans: Vec<(PathBuf, Scan)> = files
        .iter()
        .map(|f| {
            (
                f.clone(),
                scan(f, &std::fs::read_to_string(f).expect("a readable source file")),
            )
        })
        .collect();
    // Test-only files, and everything below a test-only module's folder.
    let test_files: Vec<PathBuf> = scans.iter().flat_map(|(_, s)| s.test_modules.clone()).collect();
    let is_test = |file: &Path| {
        test_files.iter().any(|t| {
            file == t
                || (t.file_name().is_some_and(|n| n == "mod.rs")
                    && t.parent().is_some_and(|d| file.starts_with(d)))
        })
    };
    let modules: BTreeSet<String> = files.iter().filter_map(|f| top_module(src, f)).collect();
    let mut graph = Graph::new();
    for (file, scan) in &scans {
        let Some(from) = top_module(src, file) else {
            continue;
        };
        let entry = graph.entry(from.clone()).or_default();
        if is_test(file) {
            continue;
        }
        for to in &scan.uses {
            if *to != from && modules.contains(to) {
                let shown = file.strip_prefix(src).unwrap_or(file).display().to_string();
                entry.entry(to.clone()).or_default().insert(shown);
            }
        }
    }
    graph
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(graph: &Graph) -> Vec<Vec<String>> {
    struct Walk<'a> {
        graph: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    fn visit<'a>(w: &mut Walk<'a>, v: &'a str) {
        let n = w.index.len();
        w.index.insert(v, n);
        w.low.insert(v, n);
        w.stack.push(v);
        w.on_stack.insert(v);
        let graph = w.graph;
        for to in graph.get(v).into_iter().flat_map(|m| m.keys()) {
            let to = to.as_str();
            if !w.index.contains_key(to) {
                visit(w, to);
                let low = w.low[v].min(w.low[to]);
                w.low.insert(v, low);
            } else if w.on_stack.contains(to) {
                let low = w.low[v].min(w.index[to]);
                w.low.insert(v, low);
            }
        }
        if w.low[v] == w.index[v] {
            let mut component = Vec::new();
            while let Some(top) = w.stack.pop() {
                w.on_stack.remove(top);
                component.push(top.to_owned());
                if top == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                w.found.push(component);
            }
        }
    }
    let mut walk = Walk {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in graph.keys() {
        if !walk.index.contains_key(v.as_str()) {
            visit(&mut walk, v);
        }
    }
    walk.found
}

fn describe(graph: &Graph, component: &[String]) -> String {
    let mut out = format!("cycle among {{{}}}:\n", component.join(", "));
    for from in component {
        for (to, files) in &graph[from] {
            if component.contains(to) {
                let files: Vec<&str> = files.iter().map(String::as_str).collect();
                out.push_str(&format!("  {from} → {to} ({})\n", files.join(", ")));
            }
        }
    }
    out
}

#[test]
fn no_module_depends_on_itself_through_others() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let graph = dependency_graph(&src);
    assert!(graph.len() >= 20, "only {} top-level modules found", graph.len());
    let found = cycles(&graph);
    let report: String = found.iter().map(|c| describe(&graph, c)).collect();
    assert!(found.is_empty(), "{report}");
}

/// The checker's output is plain data the later stages consume: the front end never reaches
/// into the stages after it.
#[test]
fn the_front_end_does_not_depend_on_the_stages_after_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let graph = dependency_graph(&src);
    let later = [
        "compile",
        "robot",
        "control",
        "backend",
        "run",
        "record",
        "script_test",
        "sweep",
        "calibrate",
        "pipeline",
        "cli",
    ];
    for front in ["parse", "check", "routine", "trajectory"] {
        let uses: Vec<&String> = graph[front]
            .keys()
            .filter(|m| later.contains(&m.as_str()))
            .collect();
        assert!(uses.is_empty(), "`{front}` uses {uses:?}");
    }
}

/// The scanner itself: it must see a path where the compiler does, and nothing in comments,
/// strings or test modules — otherwise the test above could pass with a cycle in place.
#[test]
fn the_scan_sees_paths_in_code_only() {
    let text = r##"
        use crate::alpha::Thing;
        // use crate::comment;
        /* use crate::block; */
        const S: &str = "crate::string";
        const R: &str = r#"crate::raw"#;
        fn f<'a>(c: char) -> char { if c == '{' { crate::beta::g() } else { 'x' } }
        use crate::{gamma, delta::Inner};
        #[cfg(test)]
        mod tests { use crate::tested; }
        #[cfg(test)]
        use crate::test_import;
        #[cfg(test)]
        #[path = "other_tests.rs"]
        mod other;
        fn after() { crate::epsilon::h(); }
    "##;
    let scan = scan(Path::new("src/x/mod.rs"), text);
    let names: Vec<&str> = scan.uses.iter().map(String::as_str).collect();
    assert_eq!(names, ["alpha", "beta", "delta", "epsilon", "gamma"]);
    assert_eq!(scan.test_modules, [PathBuf::from("src/x/other_tests.rs")]);
}

#[test]
fn a_cycle_is_found_and_a_chain_is_not() {
    let edge = |pairs: &[(&str, &str)]| {
        let mut graph = Graph::new();
        for (from, to) in pairs {
            graph
                .entry((*from).into())
                .or_default()
                .entry((*to).into())
                .or_default();
            graph.entry((*to).into()).or_default();
        }
        graph
    };
    assert!(cycles(&edge(&[("a", "b"), ("b", "c")])).is_empty());
    assert_eq!(
        cycles(&edge(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")])),
        [["a", "b", "c"]]
    );
}
