//! A command's output as one JSON value, and a metric path into it.
//!
//! Outputs by their file name: `.json` as is, `.toml` (a written scenario) converted, `.csv`
//! an array of rows (objects by header; numbers where a cell parses as one, null where
//! empty), `.md` an object `{"tables": [...], "rows": [...]}`: its Markdown tables' texts,
//! and each table's rows as objects by header (numbers where a cell is one).
//!
//! A path is dot-separated fields with brackets: `stats.band.median`, `c[1]`,
//! `cells[preset=tuned,controller=paper].stats.diverged` (the one element of an array whose
//! fields equal the given values), `[step=0].z2` (a CSV row), `{diverged=true}.len` (every
//! element that matches, and how many there are: `len` of an array is its length).

use serde_json::Value;
use thiserror::Error;

use super::spec::Item;

/// An output that does not parse, or a path that does not lead to a value.
#[derive(Debug, Error)]
pub enum MetricError {
    /// The output is not what its file name says.
    #[error("the output `{name}` does not parse: {reason}")]
    Parse {
        /// The output's file name.
        name: String,
        /// Why.
        reason: String,
    },
    /// A path that is not well formed.
    #[error("metric `{path}`: {reason}")]
    Syntax {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// A path whose step finds nothing (or, for a filter, more than one element).
    #[error("metric `{path}`: no single value at `{step}` ({reason})")]
    Missing {
        /// The path.
        path: String,
        /// The step that failed.
        step: String,
        /// Why.
        reason: String,
    },
}

/// Parses a command's output by its file name (stdout: `-`, read as JSON).
pub fn parse_output(name: &str, text: &str) -> Result<Value, MetricError> {
    let fail = |reason: String| MetricError::Parse {
        name: name.to_string(),
        reason,
    };
    if name.ends_with(".toml") {
        let v: toml::Value = toml::from_str(text).map_err(|e| fail(e.to_string()))?;
        serde_json::to_value(v).map_err(|e| fail(e.to_string()))
    } else if name.ends_with(".csv") {
        csv_rows(text).map_err(fail)
    } else if name.ends_with(".md") {
        let tables = markdown_tables(text);
        let rows: Vec<Value> = tables.iter().map(|t| table_rows(t)).collect();
        let tables: Vec<Value> = tables.into_iter().map(Value::String).collect();
        Ok(serde_json::json!({ "tables": tables, "rows": rows }))
    } else {
        serde_json::from_str(text).map_err(|e| fail(e.to_string()))
    }
}

fn cell_value(cell: &str) -> Value {
    if cell.is_empty() {
        return Value::Null;
    }
    match cell
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
    {
        Some(n) => Value::Number(n),
        None => Value::String(cell.to_string()),
    }
}

/// A Markdown table's cells, split on `|` that is not escaped.
fn cells(line: &str) -> Vec<String> {
    let line = line.trim().trim_start_matches('|');
    let line = line.strip_suffix('|').unwrap_or(line);
    let mut out = vec![String::new()];
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        let c = match c {
            '\\' if chars.peek() == Some(&'|') => chars.next().unwrap_or(c),
            '|' => {
                out.push(String::new());
                continue;
            }
            c => c,
        };
        if let Some(cell) = out.last_mut() {
            cell.push(c);
        }
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// A Markdown table's rows (after its header and separator) as objects by header.
fn table_rows(table: &str) -> Value {
    let mut lines = table.lines();
    let header = lines.next().map(cells).unwrap_or_default();
    let rows = lines
        .filter(|l| !l.chars().all(|c| matches!(c, '|' | '-' | ':' | ' ')))
        .map(|l| {
            let row = header
                .iter()
                .cloned()
                .zip(cells(l).into_iter().map(|c| cell_value(&c)));
            Value::Object(row.collect())
        })
        .collect();
    Value::Array(rows)
}

fn csv_rows(text: &str) -> Result<Value, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let headers = r.headers().map_err(|e| e.to_string())?.clone();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let mut row = serde_json::Map::new();
        for (h, cell) in headers.iter().zip(rec.iter()) {
            row.insert(h.to_string(), cell_value(cell));
        }
        rows.push(Value::Object(row));
    }
    Ok(Value::Array(rows))
}

/// The Markdown tables of a text (runs of lines starting with `|`), each without a trailing
/// newline.
pub fn markdown_tables(text: &str) -> Vec<String> {
    let mut tables = Vec::new();
    let mut cur: Vec<&str> = Vec::new();
    for line in text.lines().chain(std::iter::once("")) {
        if line.trim_start().starts_with('|') {
            cur.push(line);
        } else if !cur.is_empty() {
            tables.push(cur.join("\n"));
            cur.clear();
        }
    }
    tables
}

/// One step of a path: a field, an index or a filter.
#[derive(Debug, PartialEq)]
enum Step {
    Field(String),
    Index(usize),
    Filter(Vec<(String, String)>),
    Select(Vec<(String, String)>),
}

fn parse_path(path: &str) -> Result<Vec<Step>, MetricError> {
    let syntax = |reason: &str| MetricError::Syntax {
        path: path.to_string(),
        reason: reason.to_string(),
    };
    let mut steps = Vec::new();
    let mut field = String::new();
    let mut chars = path.chars();
    while let Some(c) = chars.next() {
        match c {
            '.' | '[' | '{' => {
                if !field.is_empty() {
                    steps.push(Step::Field(std::mem::take(&mut field)));
                }
                if c == '[' {
                    let inner: String = chars.by_ref().take_while(|&c| c != ']').collect();
                    let step = bracket(&inner);
                    steps.push(step.ok_or_else(|| syntax("`[…]` holds an index or k=v,…"))?);
                } else if c == '{' {
                    let inner: String = chars.by_ref().take_while(|&c| c != '}').collect();
                    let pairs = match bracket(&inner) {
                        Some(Step::Filter(p)) => p,
                        _ => return Err(syntax("`{…}` holds k=v,…")),
                    };
                    steps.push(Step::Select(pairs));
                }
            }
            ']' | '}' => return Err(syntax("a closing bracket without its opening one")),
            c => field.push(c),
        }
    }
    if !field.is_empty() {
        steps.push(Step::Field(field));
    }
    if steps.is_empty() {
        return Err(syntax("empty"));
    }
    Ok(steps)
}

fn bracket(inner: &str) -> Option<Step> {
    if let Ok(i) = inner.trim().parse::<usize>() {
        return Some(Step::Index(i));
    }
    let pairs: Option<Vec<(String, String)>> = inner
        .split(',')
        .map(|kv| {
            let (k, v) = kv.split_once('=')?;
            let k = k.trim();
            (!k.is_empty()).then(|| (k.to_string(), v.trim().to_string()))
        })
        .collect();
    pairs.filter(|p| !p.is_empty()).map(Step::Filter)
}

fn matches(v: &Value, want: &str) -> bool {
    match v {
        Value::String(s) => s == want,
        Value::Number(n) => want.parse::<f64>().ok() == n.as_f64(),
        Value::Bool(b) => want == b.to_string(),
        _ => false,
    }
}

fn select<'a>(arr: &'a [Value], kv: &'a [(String, String)]) -> impl Iterator<Item = &'a Value> {
    arr.iter().filter(move |e| {
        kv.iter()
            .all(|(k, v)| e.get(k.as_str()).is_some_and(|x| matches(x, v)))
    })
}

/// The value a path leads to.
pub fn extract(root: &Value, path: &str) -> Result<Value, MetricError> {
    let mut cur = root.clone();
    for step in parse_path(path)? {
        let missing = |reason: &str| MetricError::Missing {
            path: path.to_string(),
            step: format!("{step:?}"),
            reason: reason.to_string(),
        };
        cur = match (&step, &cur) {
            (Step::Field(f), Value::Array(a)) if f == "len" => Value::from(a.len()),
            (Step::Field(f), _) => cur
                .get(f.as_str())
                .cloned()
                .ok_or_else(|| missing("no such field"))?,
            (Step::Index(i), _) => cur
                .get(*i)
                .cloned()
                .ok_or_else(|| missing("no such index"))?,
            (Step::Filter(kv), Value::Array(arr)) => {
                let mut hits = select(arr, kv);
                let first = hits.next().ok_or_else(|| missing("no element matches"))?;
                if hits.next().is_some() {
                    return Err(missing("more than one element matches"));
                }
                first.clone()
            }
            (Step::Select(kv), Value::Array(arr)) => {
                Value::Array(select(arr, kv).cloned().collect())
            }
            (Step::Filter(_) | Step::Select(_), _) => return Err(missing("not an array")),
        };
    }
    Ok(cur)
}

/// A measured value as a claim's item: numbers (and numeric strings) times `scale`, booleans
/// as 1 or 0, null as `"none"`, other text as it is (a table).
pub fn item_of(v: &Value, scale: f64) -> Item {
    match v {
        Value::Number(n) => n
            .as_f64()
            .map_or(Item::Text("none".into()), |x| Item::Number(x * scale)),
        Value::Bool(b) => Item::Number(if *b { 1.0 } else { 0.0 }),
        Value::String(s) => match s.parse::<f64>() {
            Ok(x) => Item::Number(x * scale),
            Err(_) => Item::Text(s.clone()),
        },
        _ => Item::Text("none".into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_with_fields_indices_and_filters() {
        let v = serde_json::json!({"cells": [
            {"preset": "tuned", "x": 0.5, "stats": {"band": [1.0, 2.0]}},
            {"preset": "paper", "x": -0.5, "stats": {"band": [3.0, 4.0]}}
        ]});
        let got = extract(&v, "cells[preset=paper].stats.band[1]").expect("value");
        assert_eq!(got, serde_json::json!(4.0));
        assert_eq!(extract(&v, "cells[x=0.5].preset").expect("x"), "tuned");
        let e = extract(&v, "cells[preset=none].x")
            .expect_err("no match")
            .to_string();
        assert!(e.contains("no element matches"), "{e}");
        assert!(extract(&v, "cells[0].stats.iae").is_err());
        assert_eq!(
            extract(&v, "cells{preset=tuned}.len").expect("len"),
            serde_json::json!(1)
        );
        assert_eq!(
            extract(&v, "cells{preset=none}.len").expect("0"),
            serde_json::json!(0)
        );
        assert!(matches!(parse_path("a]"), Err(MetricError::Syntax { .. })));
    }

    #[test]
    fn csv_toml_and_markdown_outputs() {
        let rows = parse_output("t.csv", "step,z2,name\n0,-0.6,a\n1,,b\n").expect("csv");
        assert_eq!(
            extract(&rows, "[step=0].z2").expect("z2"),
            serde_json::json!(-0.6)
        );
        assert_eq!(extract(&rows, "[1].z2").expect("null"), Value::Null);
        let t = parse_output("s.toml", "[a.b]\nc = [2.5, 8]\n").expect("toml");
        assert_eq!(extract(&t, "a.b.c[1]").expect("c"), serde_json::json!(8));
        let md = parse_output("a.md", "# x\n\n| a |\n|---|\n| 1 |\n\ntext\n| b |\n").expect("md");
        assert_eq!(extract(&md, "tables[0]").expect("t"), "| a |\n|---|\n| 1 |");
        assert_eq!(extract(&md, "tables[1]").expect("t"), "| b |");
        assert_eq!(
            extract(&md, "rows[0][a=1].a").expect("row"),
            serde_json::json!(1.0)
        );
        let md =
            parse_output("b.md", "| x \\| y | n |\n|---|---:|\n| p \\| q | 3 |\n").expect("md");
        assert_eq!(
            extract(&md, "rows[0][0].n").expect("n"),
            serde_json::json!(3.0)
        );
        assert_eq!(extract(&md, "rows[0][0].x | y").expect("x"), "p | q");
        assert!(parse_output("x.json", "{").is_err());
        assert_eq!(item_of(&serde_json::json!(0.5), 2.0), Item::Number(1.0));
        assert_eq!(item_of(&serde_json::json!(true), 1.0), Item::Number(1.0));
        assert_eq!(item_of(&Value::Null, 1.0), Item::Text("none".into()));
    }
}
