//! The README's workspace table says which vidloc crates each crate depends on; this keeps it
//! true to the Cargo.toml files (every crate has a row, and each row's list is exactly the
//! crate's `vidloc-*` dependencies).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

fn workspace() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .parent()
        .unwrap()
}

/// Crate name → the `vidloc-*` crates of its `[dependencies]` (short names: `data`, `nn`, …).
fn cargo_dependencies() -> BTreeMap<String, BTreeSet<String>> {
    let mut out = BTreeMap::new();
    for entry in std::fs::read_dir(workspace().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let Ok(text) = std::fs::read_to_string(dir.join("Cargo.toml")) else {
            continue;
        };
        let manifest: toml::Table = text.parse().unwrap();
        let name = manifest["package"]["name"].as_str().unwrap().to_string();
        let deps = manifest
            .get("dependencies")
            .and_then(|d| d.as_table())
            .map(|d| {
                d.keys()
                    .filter_map(|k| k.strip_prefix("vidloc-"))
                    .map(str::to_string)
                    .collect()
            })
            .unwrap_or_default();
        out.insert(name, deps);
    }
    out
}

/// Crate name → the crates its README row lists (short names).
fn readme_table(known: &BTreeSet<String>) -> BTreeMap<String, BTreeSet<String>> {
    let readme = std::fs::read_to_string(workspace().join("README.md")).unwrap();
    let section = readme.split("## Workspace").nth(1).expect("a Workspace section");
    section
        .lines()
        .take_while(|l| !l.starts_with("## "))
        .filter_map(|line| {
            let cells: Vec<&str> = line.split('|').map(str::trim).collect();
            let name = cells.get(1)?.strip_prefix("`vidloc-")?.strip_suffix('`')?;
            let deps = cells.get(3)?;
            let listed = deps
                .split(|c: char| !c.is_ascii_alphanumeric())
                .filter(|w| known.contains(*w))
                .map(str::to_string)
                .collect();
            Some((format!("vidloc-{name}"), listed))
        })
        .collect()
}

#[test]
fn the_readme_workspace_table_matches_the_cargo_files() {
    let cargo = cargo_dependencies();
    let known: BTreeSet<String> = cargo.keys().map(|k| k["vidloc-".len()..].to_string()).collect();
    let table = readme_table(&known);
    assert_eq!(
        table.keys().collect::<Vec<_>>(),
        cargo.keys().collect::<Vec<_>>(),
        "a README row per crate"
    );
    for (name, deps) in &cargo {
        assert_eq!(&table[name], deps, "{name}: README row vs Cargo.toml");
    }
}
