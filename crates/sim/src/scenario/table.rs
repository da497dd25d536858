//! Building a scenario as a TOML table (sweeps, the live page), then parsing it once.

/// Set the dotted `key` (`controller.kp`, `initial.q[2]`) of `table` to `value`, creating tables
/// on the way; an index replaces one element of an existing array.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, tables) = parts.split_last().ok_or("empty key")?;
    let cur = tables_along(table, tables, false)?;
    match last.find('[') {
        None => {
            cur.insert(last.to_string(), value);
        }
        Some(i) => {
            let name = &last[..i];
            let idx: usize =
                last[i + 1..].trim_end_matches(']').parse().map_err(|_| format!("bad index in `{last}`"))?;
            let arr = cur
                .get_mut(name)
                .and_then(toml::Value::as_array_mut)
                .ok_or_else(|| format!("`{name}` is not an array"))?;
            let slot = arr.get_mut(idx).ok_or_else(|| format!("`{name}` has no element {idx}"))?;
            *slot = value;
        }
    }
    Ok(())
}

/// Deep merge: every value of `over` replaces the one at its path in `base` (tables are merged
/// key by key, anything else, arrays included, is replaced whole); the same path walk as
/// [`set_dotted`], except that a table replaces a value in its way.
pub fn merge_table(base: &mut toml::Table, over: toml::Table) {
    fn walk(base: &mut toml::Table, path: &mut Vec<String>, over: toml::Table) {
        for (k, v) in over {
            match v {
                toml::Value::Table(t) => {
                    path.push(k);
                    // the table exists afterwards even when `t` is empty
                    tables_along(base, &path.iter().map(String::as_str).collect::<Vec<_>>(), true)
                        .expect("replaces in its way");
                    walk(base, path, t);
                    path.pop();
                }
                v => {
                    let tables: Vec<&str> = path.iter().map(String::as_str).collect();
                    tables_along(base, &tables, true).expect("replaces in its way").insert(k, v);
                }
            }
        }
    }
    walk(base, &mut Vec::new(), over)
}

/// The table at `path` below `t`, created where missing; a value in the way is an error, or
/// replaced by a table with `replace`.
fn tables_along<'t>(t: &'t mut toml::Table, path: &[&str], replace: bool) -> Result<&'t mut toml::Table, String> {
    let mut cur = t;
    for p in path {
        let entry = cur.entry(p.to_string()).or_insert_with(|| toml::Table::new().into());
        if replace && !entry.is_table() {
            *entry = toml::Table::new().into();
        }
        cur = entry.as_table_mut().ok_or_else(|| format!("`{p}` is not a table"))?;
    }
    Ok(cur)
}
