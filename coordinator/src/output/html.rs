//! `report.html`: the report's blocks ([`super::report::blocks`]) as one
//! self-contained page — a table of contents, every figure inline, and the
//! animated walks: the stages' [`Animation`]s as JSON data, drawn by a small
//! inline script as a stick figure in pitch and roll view, one slice every
//! 0.04 s, with play/pause and the slice number. No network access, no
//! external script or style. Like report.md it depends only on the results.

use std::collections::BTreeMap;
use std::fmt::Write;

use experiments::stage::Animation;

use super::RunRecord;
use super::report::{Block, blocks};

/// The page's styles.
const STYLE: &str = include_str!("report.css");
/// The animation player (plain JavaScript, no libraries).
const PLAYER: &str = include_str!("player.js");

/// Renders `report.html`; `svgs` maps figure names to their SVG documents.
pub fn page(run: &RunRecord, svgs: &BTreeMap<String, String>) -> String {
    let blocks = blocks(run);
    let animations: Vec<&Animation> = run
        .results
        .iter()
        .flat_map(|r| &r.output.animations)
        .collect();
    let mut h = String::new();
    let title = blocks
        .iter()
        .find_map(|b| match b {
            Block::Heading { level: 1, text, .. } => Some(text.as_str()),
            _ => None,
        })
        .unwrap_or("gaitfarm");
    head(&mut h, title);
    contents(&mut h, &blocks);
    h.push_str("<main>\n");
    let mut list = false;
    for b in &blocks {
        let item = matches!(b, Block::Paragraph(t) if t.starts_with("- "));
        if list && !item {
            h.push_str("</ul>\n");
            list = false;
        }
        match b {
            Block::Heading { level, text: t, id } => {
                let _ = writeln!(h, "<h{level} id=\"{id}\">{}</h{level}>", inline(t));
            }
            Block::Paragraph(t) if item => {
                if !list {
                    h.push_str("<ul>\n");
                    list = true;
                }
                let _ = writeln!(h, "<li>{}</li>", inline(&t[2..]));
            }
            Block::Paragraph(t) => {
                let _ = writeln!(h, "<p>{}</p>", inline(t));
            }
            Block::Table {
                csv,
                columns,
                rows,
                right,
            } => table(&mut h, csv.as_ref(), columns, rows, right),
            Block::Figure { name, title } => figure(&mut h, name, title, svgs),
            Block::Animations => walks(&mut h, &animations),
        }
    }
    if list {
        h.push_str("</ul>\n");
    }
    h.push_str("</main>\n");
    scripts(&mut h, &animations);
    h.push_str("</body>\n</html>\n");
    h
}

/// The document's start: its head, with the styles, and `<body>`.
fn head(h: &mut String, title: &str) {
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n",
        text(title)
    );
}

/// The table of contents: every level-2 heading, level 3 beneath.
fn contents(h: &mut String, blocks: &[Block]) {
    h.push_str("<nav id=\"toc\"><h2>Contents</h2>\n<ul>\n");
    let mut open = false;
    for b in blocks {
        if let Block::Heading { level, text: t, id } = b {
            match level {
                2 => {
                    if open {
                        h.push_str("</ul></li>\n");
                    }
                    let _ = write!(h, "<li><a href=\"#{id}\">{}</a><ul>", inline(t));
                    open = true;
                }
                3 => {
                    let _ = write!(h, "<li><a href=\"#{id}\">{}</a></li>", inline(t));
                }
                _ => {}
            }
        }
    }
    if open {
        h.push_str("</ul></li>\n");
    }
    h.push_str("</ul></nav>\n");
}

/// A table: its CSV's name and link, then its cells when it has any.
fn table(
    h: &mut String,
    csv: Option<&(String, usize)>,
    columns: &[String],
    rows: &[Vec<String>],
    right: &[bool],
) {
    if let Some((name, n)) = csv {
        let _ = writeln!(
            h,
            "<p class=\"table-name\"><b>Table <code>{}</code></b> ({n} row{}): \
             <a href=\"{}.csv\">{}.csv</a></p>",
            text(name),
            if *n == 1 { "" } else { "s" },
            attr(name),
            text(name)
        );
    }
    if columns.is_empty() {
        return;
    }
    h.push_str("<div class=\"table\"><table>\n<thead><tr>");
    for c in columns {
        let _ = write!(h, "<th>{}</th>", text(c));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for r in rows {
        h.push_str("<tr>");
        for (i, c) in r.iter().enumerate() {
            let class = if right.get(i).copied().unwrap_or(false) {
                " class=\"num\""
            } else {
                ""
            };
            let _ = write!(h, "<td{class}>{}</td>", inline(c));
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody></table></div>\n");
}

/// A figure, its SVG inline.
fn figure(h: &mut String, name: &str, title: &str, svgs: &BTreeMap<String, String>) {
    let svg = svgs.get(name).map_or("", |s| inline_svg(s));
    let _ = writeln!(
        h,
        "<figure id=\"fig-{}\">{svg}<figcaption>{} \
         (<a href=\"figures/{}.svg\">SVG</a>)</figcaption></figure>",
        attr(name),
        inline(title),
        attr(name)
    );
}

/// The placeholders of the animated walks, which the player fills.
fn walks(h: &mut String, animations: &[&Animation]) {
    for a in animations {
        let _ = writeln!(
            h,
            "<figure class=\"walk\" id=\"walk-{name}\" data-walk=\"{name}\">\
             <figcaption>{}</figcaption></figure>",
            inline(&a.title),
            name = attr(&a.name)
        );
    }
}

/// The walks' data and the player, when there are walks.
fn scripts(h: &mut String, animations: &[&Animation]) {
    if !animations.is_empty() {
        h.push_str("<script type=\"application/json\" id=\"walks\">");
        h.push_str(&animations_json(animations).replace("</", "<\\/"));
        h.push_str("</script>\n<script>\n");
        h.push_str(PLAYER);
        h.push_str("</script>\n");
    }
}

/// The animations as JSON: per walk its name, title, slice time (s), the
/// terrain `[[x, z|null], ...]` and the frames
/// `[step, side, foot xyz, hip xyz, free hip xyz, free foot xyz]`, in mm
/// rounded to 0.1 mm.
pub fn animations_json(animations: &[&Animation]) -> String {
    let mut j = String::from("[");
    for (i, a) in animations.iter().enumerate() {
        if i > 0 {
            j.push(',');
        }
        let _ = write!(
            j,
            "\n{{\"name\":{},\"title\":{},\"slice_s\":{},\"terrain\":[",
            json_string(&a.name),
            json_string(&a.title),
            a.slice_s
        );
        for (k, (x, z)) in a.terrain.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let z = z.map_or("null".to_owned(), mm);
            let _ = write!(j, "[{},{z}]", mm(*x));
        }
        j.push_str("],\"frames\":[");
        for (k, f) in a.frames.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let _ = write!(j, "[{},{}", f.step, if f.side < 0.0 { -1 } else { 1 });
            for p in &f.joints {
                for v in p {
                    let _ = write!(j, ",{}", mm(*v));
                }
            }
            j.push(']');
        }
        j.push_str("]}");
    }
    j.push_str("\n]");
    j
}

/// Metres as millimetres to 0.1 mm, shortest form (`12.3`, `-4`, `0`).
fn mm(v: f64) -> String {
    if !v.is_finite() {
        return "null".into();
    }
    let r = (v * 10_000.0).round() / 10.0;
    let s = format!("{r:.1}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

fn json_string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// An SVG document without its XML prolog, so it can sit in the page.
fn inline_svg(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// Text escaped for HTML.
pub fn text(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            c => o.push(c),
        }
    }
    o
}

/// Text escaped for an attribute value.
fn attr(s: &str) -> String {
    text(s).replace('"', "&quot;")
}

/// Markdown inline text as HTML: code spans, `**strong**`, `*emphasis*`
/// and `[text](href)` links; everything else escaped.
pub fn inline(s: &str) -> String {
    let chars: Vec<char> = s.chars().collect();
    let mut o = String::new();
    let mut i = 0;
    let find = |from: usize, pat: &[char]| -> Option<usize> {
        (from..chars.len().saturating_sub(pat.len() - 1)).find(|&k| chars[k..].starts_with(pat))
    };
    let mut strong = false;
    let mut em = false;
    while i < chars.len() {
        let c = chars[i];
        if c == '\\' && i + 1 < chars.len() {
            o.push_str(&text(&chars[i + 1].to_string()));
            i += 2;
            continue;
        }
        if c == '`'
            && let Some(end) = find(i + 1, &['`'])
        {
            let code: String = chars[i + 1..end].iter().collect();
            let _ = write!(o, "<code>{}</code>", text(&code));
            i = end + 1;
            continue;
        }
        if c == '*' && chars.get(i + 1) == Some(&'*') {
            if strong || find(i + 2, &['*', '*']).is_some() {
                o.push_str(if strong { "</strong>" } else { "<strong>" });
                strong = !strong;
                i += 2;
                continue;
            }
        } else if c == '*' {
            let closes = em && i > 0 && chars[i - 1] != ' ';
            let opens =
                !em && chars.get(i + 1).is_some_and(|n| *n != ' ') && find(i + 1, &['*']).is_some();
            if closes || opens {
                o.push_str(if em { "</em>" } else { "<em>" });
                em = !em;
                i += 1;
                continue;
            }
        }
        if c == '['
            && let Some(close) = find(i + 1, &[']', '('])
            && let Some(end) = find(close + 2, &[')'])
        {
            let label: String = chars[i + 1..close].iter().collect();
            let href: String = chars[close + 2..end].iter().collect();
            if !href.contains(' ') && !href.contains(':') {
                let _ = write!(o, "<a href=\"{}\">{}</a>", attr(&href), inline(&label));
                i = end + 1;
                continue;
            }
        }
        o.push_str(&text(&c.to_string()));
        i += 1;
    }
    if em {
        o.push_str("</em>");
    }
    if strong {
        o.push_str("</strong>");
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_markdown_becomes_html() {
        assert_eq!(
            inline("a `x<y` and **b** and *c* [m](manifest.toml) 2 * 3"),
            "a <code>x&lt;y</code> and <strong>b</strong> and <em>c</em> \
             <a href=\"manifest.toml\">m</a> 2 * 3"
        );
        assert_eq!(inline("\\[a\\] \\| b"), "[a] | b");
        assert_eq!(inline("[web](https://x.org)"), "[web](https://x.org)");
    }

    #[test]
    fn millimetres_are_short() {
        assert_eq!(mm(0.0123456), "12.3");
        assert_eq!(mm(-0.00001), "0");
        assert_eq!(mm(0.004), "4");
    }
}
