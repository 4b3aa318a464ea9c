//! No module of any crate of the workspace imports, directly or through
//! others, a module that imports it back. Cargo already forbids circles
//! between crates (which is how the science's layers are enforced); this
//! test forbids them between the modules of one crate.
//!
//! Every `src/` file reachable from a crate's `lib.rs` or `main.rs` is
//! parsed with `syn`. A module depends on the module each path it writes
//! names: the leaves of its `use` trees, paths inline in its code, and
//! `crate::`, `$crate::`, `super::` and `self::` paths inside macro calls.
//! A path through a name another module re-exports (`pub use`) resolves to
//! the module that defines it. Declaring a child (`mod child;`) is not a
//! dependency; using it is. A module using its own ancestors (`super::`,
//! `use super::*` in a test module, a stage file reading its experiment's
//! `Inputs` from `mod.rs`) is not one either: a module is part of the
//! modules it is nested in, so what counts are circles between siblings
//! and across subtrees.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use proc_macro2::{TokenStream, TokenTree};
use syn::visit::Visit;

/// A module's path from its crate's root (`[]` is the root).
type ModPath = Vec<String>;

#[derive(Debug, Default)]
struct Module {
    file: PathBuf,
    /// Paths written in the module, as absolute segment lists.
    uses: Vec<Vec<String>>,
    /// Names the module's `use` items bind, to the absolute path bound.
    binds: BTreeMap<String, Vec<String>>,
}

#[derive(Debug, Default)]
struct Crate {
    modules: BTreeMap<ModPath, Module>,
}

/// Collects the paths written in one module (not in its inline children).
struct Collector<'a> {
    here: &'a ModPath,
    children: &'a BTreeSet<String>,
    uses: Vec<Vec<String>>,
    binds: BTreeMap<String, Vec<String>>,
}

impl Collector<'_> {
    /// The absolute path of `segs` written in this module; `None` for a
    /// path that starts outside the crate (another crate, a local name).
    fn absolute(&self, segs: &[String]) -> Option<Vec<String>> {
        let first = segs.first()?;
        let mut base = match first.as_str() {
            "crate" => Vec::new(),
            "self" => self.here.clone(),
            "super" => {
                let mut b = self.here.clone();
                let mut rest = segs;
                while rest.first().is_some_and(|s| s == "super") {
                    b.pop();
                    rest = &rest[1..];
                }
                b.extend(rest.iter().cloned());
                return Some(b);
            }
            // A bare name is a local (a closure's `tests`), not the child.
            child if segs.len() > 1 && self.children.contains(child) => {
                let mut b = self.here.clone();
                b.push(child.to_owned());
                b
            }
            _ => return None,
        };
        base.extend(segs[1..].iter().cloned());
        Some(base)
    }

    fn record(&mut self, segs: &[String]) {
        if let Some(abs) = self.absolute(segs) {
            self.uses.push(abs);
        }
    }

    fn use_tree(&mut self, prefix: &mut Vec<String>, tree: &syn::UseTree) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(prefix, &p.tree);
                prefix.pop();
            }
            syn::UseTree::Name(n) => self.bind(prefix, &n.ident, &n.ident),
            syn::UseTree::Rename(r) => self.bind(prefix, &r.ident, &r.rename),
            syn::UseTree::Glob(_) => self.record(&prefix.clone()),
            syn::UseTree::Group(g) => {
                for t in &g.items {
                    self.use_tree(prefix, t);
                }
            }
        }
    }

    fn bind(&mut self, prefix: &[String], ident: &syn::Ident, name: &syn::Ident) {
        let mut segs = prefix.to_vec();
        if ident != "self" {
            segs.push(ident.to_string());
        }
        if let Some(abs) = self.absolute(&segs) {
            self.binds.insert(name.to_string(), abs.clone());
            self.uses.push(abs);
        }
    }

    /// `crate::a::b`, `$crate::a`, `super::a`, `self::a` in macro tokens.
    fn tokens(&mut self, tokens: TokenStream) {
        let trees: Vec<TokenTree> = tokens.into_iter().collect();
        let mut i = 0;
        while i < trees.len() {
            match &trees[i] {
                TokenTree::Group(g) => self.tokens(g.stream()),
                TokenTree::Ident(id) if ["crate", "super", "self"].contains(&&*id.to_string()) => {
                    let mut segs = vec![id.to_string()];
                    let mut j = i + 1;
                    while let (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b))) =
                        (trees.get(j), trees.get(j + 1))
                    {
                        let Some(TokenTree::Ident(next)) = trees.get(j + 2) else {
                            break;
                        };
                        if a.as_char() != ':' || b.as_char() != ':' {
                            break;
                        }
                        segs.push(next.to_string());
                        j += 3;
                    }
                    if segs.len() > 1 {
                        self.record(&segs);
                    }
                    i = j;
                    continue;
                }
                _ => {}
            }
            i += 1;
        }
    }
}

impl<'ast> Visit<'ast> for Collector<'_> {
    fn visit_item_mod(&mut self, _: &'ast syn::ItemMod) {
        // An inline child is a module of its own (see `load`).
    }
    fn visit_item_use(&mut self, u: &'ast syn::ItemUse) {
        self.use_tree(&mut Vec::new(), &u.tree);
    }
    fn visit_path(&mut self, p: &'ast syn::Path) {
        let segs: Vec<String> = p.segments.iter().map(|s| s.ident.to_string()).collect();
        self.record(&segs);
        syn::visit::visit_path(self, p);
    }
    fn visit_macro(&mut self, m: &'ast syn::Macro) {
        self.visit_path(&m.path);
        self.tokens(m.tokens.clone());
    }
}

/// Loads the module at `here` from `items`; `dir` is where its file
/// children live.
fn load(krate: &mut Crate, here: ModPath, file: &Path, dir: &Path, items: &[syn::Item]) {
    let mut children = BTreeSet::new();
    for item in items {
        if let syn::Item::Mod(m) = item {
            children.insert(m.ident.to_string());
        }
    }
    let mut c = Collector {
        here: &here,
        children: &children,
        uses: Vec::new(),
        binds: BTreeMap::new(),
    };
    for item in items {
        c.visit_item(item);
    }
    let (uses, binds) = (c.uses, c.binds);
    for item in items {
        let syn::Item::Mod(m) = item else { continue };
        let name = m.ident.to_string();
        let mut path = here.clone();
        path.push(name.clone());
        match &m.content {
            Some((_, inner)) => load(krate, path, file, &dir.join(&name), inner),
            None => {
                let flat = dir.join(format!("{name}.rs"));
                let (child, child_dir) = if flat.exists() {
                    (flat, dir.join(&name))
                } else {
                    (dir.join(&name).join("mod.rs"), dir.join(&name))
                };
                let text = std::fs::read_to_string(&child)
                    .unwrap_or_else(|e| panic!("{}: {e}", child.display()));
                let parsed =
                    syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", child.display()));
                load(krate, path, &child, &child_dir, &parsed.items);
            }
        }
    }
    krate.modules.insert(
        here,
        Module {
            file: file.to_owned(),
            uses,
            binds,
        },
    );
}

fn parse_crate(root: &Path) -> Crate {
    let text = std::fs::read_to_string(root).unwrap();
    let parsed = syn::parse_file(&text).unwrap_or_else(|e| panic!("{}: {e}", root.display()));
    let mut krate = Crate::default();
    load(
        &mut krate,
        Vec::new(),
        root,
        root.parent().unwrap(),
        &parsed.items,
    );
    krate
}

impl Crate {
    /// The module an absolute path names: its longest prefix that is a
    /// module, followed through the re-exports of that module.
    fn target(&self, path: &[String], depth: usize) -> ModPath {
        let mut n = path.len();
        while n > 0 && !self.modules.contains_key(&path[..n]) {
            n -= 1;
        }
        let module = path[..n].to_vec();
        let bound = path
            .get(n)
            .and_then(|next| self.modules[&module].binds.get(next));
        match bound {
            Some(bound) if depth < 8 => {
                let mut through = bound.clone();
                through.extend(path[n + 1..].iter().cloned());
                self.target(&through, depth + 1)
            }
            _ => module,
        }
    }

    fn edges(&self) -> BTreeMap<&ModPath, BTreeSet<ModPath>> {
        self.modules
            .iter()
            .map(|(from, m)| {
                let to = m
                    .uses
                    .iter()
                    .map(|p| self.target(p, 0))
                    .filter(|t| !from.starts_with(t))
                    .collect();
                (from, to)
            })
            .collect()
    }

    /// Every circle: the strongly connected components of more than one
    /// module (Tarjan's algorithm).
    fn circles(&self) -> Vec<Vec<ModPath>> {
        struct Tarjan<'a> {
            edges: &'a BTreeMap<&'a ModPath, BTreeSet<ModPath>>,
            index: BTreeMap<ModPath, (usize, usize)>,
            stack: Vec<ModPath>,
            on: BTreeSet<ModPath>,
            next: usize,
            out: Vec<Vec<ModPath>>,
        }
        impl Tarjan<'_> {
            fn visit(&mut self, v: &ModPath) {
                self.index.insert(v.clone(), (self.next, self.next));
                self.next += 1;
                self.stack.push(v.clone());
                self.on.insert(v.clone());
                for w in self.edges.get(v).into_iter().flatten() {
                    if !self.index.contains_key(w) {
                        self.visit(w);
                        let low = self.index[w].1.min(self.index[v].1);
                        self.index.get_mut(v).unwrap().1 = low;
                    } else if self.on.contains(w) {
                        let low = self.index[w].0.min(self.index[v].1);
                        self.index.get_mut(v).unwrap().1 = low;
                    }
                }
                if self.index[v].0 == self.index[v].1 {
                    let mut scc = Vec::new();
                    loop {
                        let w = self.stack.pop().unwrap();
                        self.on.remove(&w);
                        let done = &w == v;
                        scc.push(w);
                        if done {
                            break;
                        }
                    }
                    if scc.len() > 1 {
                        scc.sort();
                        self.out.push(scc);
                    }
                }
            }
        }
        let edges = self.edges();
        let mut t = Tarjan {
            edges: &edges,
            index: BTreeMap::new(),
            stack: Vec::new(),
            on: BTreeSet::new(),
            next: 0,
            out: Vec::new(),
        };
        for v in self.modules.keys() {
            if !t.index.contains_key(v) {
                t.visit(v);
            }
        }
        t.out
    }
}

/// Every crate root of the workspace: each member's `src/lib.rs` and
/// `src/main.rs`.
fn crate_roots() -> Vec<PathBuf> {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(workspace.join("Cargo.toml")).unwrap()).unwrap();
    let members = manifest["workspace"]["members"].as_array().unwrap();
    let mut roots = Vec::new();
    for m in members {
        for root in ["src/lib.rs", "src/main.rs"] {
            let p = workspace.join(m.as_str().unwrap()).join(root);
            if p.exists() {
                roots.push(p);
            }
        }
    }
    roots
}

fn name(krate: &Path, m: &ModPath) -> String {
    let k = krate
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .file_name()
        .unwrap();
    let mut s = k.to_string_lossy().into_owned();
    for seg in m {
        s.push_str("::");
        s.push_str(seg);
    }
    s
}

#[test]
fn no_module_of_any_crate_is_in_a_circle() {
    let roots = crate_roots();
    assert!(
        roots.len() >= 14,
        "expected every crate of the workspace, found {roots:?}"
    );
    let mut found = Vec::new();
    for root in &roots {
        let krate = parse_crate(root);
        for circle in krate.circles() {
            let names: Vec<String> = circle
                .iter()
                .map(|m| format!("{} ({})", name(root, m), krate.modules[m].file.display()))
                .collect();
            let mut text = names.join(" ↔ ");
            for from in &circle {
                for path in &krate.modules[from].uses {
                    let to = krate.target(path, 0);
                    if !from.starts_with(&to) && circle.contains(&to) {
                        text.push_str(&format!(
                            "\n    {} uses {}",
                            name(root, from),
                            path.join("::")
                        ));
                    }
                }
            }
            found.push(text);
        }
    }
    assert!(
        found.is_empty(),
        "{} circle(s) between modules:\n{}",
        found.len(),
        found.join("\n")
    );
}

/// The detector sees what it must: circles through a re-export, a child
/// module and a macro call; and a child using its parent is no circle.
#[test]
fn the_detector_finds_planted_circles() {
    let tmp = tempfile::tempdir().unwrap();
    let src = tmp.path().join("planted").join("src");
    std::fs::create_dir_all(src.join("b")).unwrap();
    let write = |p: &str, t: &str| std::fs::write(src.join(p), t).unwrap();
    write(
        "lib.rs",
        "mod a;\nmod b;\nmod c;\npub use a::Thing;\nmod t { #[test] fn x() { let _ = super::a::f(); } }\n",
    );
    write("a.rs", "pub struct Thing;\npub fn f() { crate::b::g(); }\n");
    write("b/mod.rs", "mod inner;\npub fn g() {}\n");
    write(
        "b/inner.rs",
        "pub fn h() -> crate::Thing { format!(\"{}\", $crate::c::K); crate::Thing }\n",
    );
    write(
        "c.rs",
        "pub const K: u8 = 0;\npub fn k() { super::b::g() }\n",
    );
    let krate = parse_crate(&src.join("lib.rs"));
    let circles = krate.circles();
    assert!(circles.is_empty(), "{circles:?}");

    // b uses its child inner, which uses a (through the root's re-export)
    // and c; a and c use b: one circle of the four.
    write("b/mod.rs", "mod inner;\npub fn g() { inner::h(); }\n");
    let circles = parse_crate(&src.join("lib.rs")).circles();
    let s = |v: &[&str]| v.iter().map(|x| (*x).to_owned()).collect::<Vec<_>>();
    assert_eq!(
        circles,
        vec![vec![s(&["a"]), s(&["b"]), s(&["b", "inner"]), s(&["c"])]]
    );

    // c ↔ b, seen only inside a macro call in b.
    write(
        "b/mod.rs",
        "mod inner;\npub fn g() { println!(\"{}\", crate::c::K); }\n",
    );
    let circles = parse_crate(&src.join("lib.rs")).circles();
    assert_eq!(circles, vec![vec![s(&["b"]), s(&["c"])]]);

    // A parent using its child, which uses the parent: nesting, no circle.
    write(
        "b/mod.rs",
        "mod inner;\npub fn g() { inner::h(); }\npub struct T;\n",
    );
    write("b/inner.rs", "pub fn h() -> super::T { super::T }\n");
    let circles = parse_crate(&src.join("lib.rs")).circles();
    assert!(circles.is_empty(), "{circles:?}");
}
