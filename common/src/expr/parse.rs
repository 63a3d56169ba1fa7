//! Rewrites an expression into a fully parenthesised form with ordinary maths precedence
//! before exmex compiles it. exmex binds a unary minus tighter than `^` (`-x1^2` = (−x1)²) and
//! evaluates `^` from the left (`2^3^2` = 64); here, as in maths:
//! - `^` binds tightest and is right-associative: `2^3^2` = 2^9, `2^-1` = 0.5;
//! - a prefix minus (or plus) applies to the whole power: `-x1^2` = −(x1²), `3*-x1^2` = 3·(−x1²);
//! - `*`, `/` before `+`, `-`, each evaluated from the left;
//! - `f(a)` is a call, `f(a)^2` = (f(a))²; a function written without parentheses applies to
//!   the power after it, like a prefix minus: `sin x1^2` = sin(x1²).
//!
//! Number literals are written out in plain decimal (exmex does not read `1e12`), and a
//! literal that is not a finite f64 (`1e400`) is refused.

/// Functions of one argument exmex provides.
const UNARY_FUNCTIONS: &[&str] = &[
    "abs", "signum", "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh",
    "acosh", "atanh", "floor", "round", "ceil", "trunc", "fract", "exp", "sqrt", "cbrt", "ln",
    "log2", "log10", "log",
];
/// Functions of two arguments exmex provides (written `min(a, b)`).
const BINARY_FUNCTIONS: &[&str] = &["atan2", "min", "max"];
/// Deepest nesting of parentheses and prefix operators accepted.
const MAX_DEPTH: usize = 200;

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    /// A name: variable, constant or function.
    Name(String),
    /// A variable written in braces, `{x}` (kept as written).
    Braced(String),
    Op(char),
    Open,
    Close,
    Comma,
}

/// (0-based character index, message).
pub type ParseError = (usize, String);

fn starts_name(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || ('α'..='ω').contains(&c) || ('Α'..='Ω').contains(&c)
}

fn continues_name(c: char) -> bool {
    starts_name(c) || c.is_ascii_digit()
}

fn tokenize(text: &str) -> Result<Vec<(usize, Tok)>, ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let start = i;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)) {
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            // An exponent `e[+-]digits` that ends the word.
            let mut j = i;
            if j < chars.len() && (chars[j] == 'e' || chars[j] == 'E') {
                j += 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                let digits = j;
                while j < chars.len() && chars[j].is_ascii_digit() {
                    j += 1;
                }
                if j > digits && !chars.get(j).is_some_and(|c| continues_name(*c)) {
                    i = j;
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 = literal
                .parse()
                .map_err(|_| (start, format!("malformed number `{literal}`")))?;
            if !value.is_finite() {
                return Err((
                    start,
                    format!(
                        "number `{literal}` is out of range: literals must be finite, \
                         of magnitude below 1.8e308"
                    ),
                ));
            }
            out.push((start, Tok::Num(value)));
            continue;
        }
        if starts_name(c) {
            while i < chars.len() && continues_name(chars[i]) {
                i += 1;
            }
            out.push((start, Tok::Name(chars[start..i].iter().collect())));
            continue;
        }
        i += 1;
        let tok = match c {
            '+' | '-' | '*' | '/' | '^' => Tok::Op(c),
            '(' => Tok::Open,
            ')' => Tok::Close,
            ',' => Tok::Comma,
            '{' => {
                let close = chars[i..]
                    .iter()
                    .position(|c| *c == '}')
                    .ok_or((start, "`{` is never closed".to_string()))?;
                let name: String = chars[i..i + close].iter().collect();
                i += close + 1;
                Tok::Braced(name)
            }
            other => return Err((start, format!("unexpected character `{other}`"))),
        };
        out.push((start, tok));
    }
    Ok(out)
}

struct Parser {
    toks: Vec<(usize, Tok)>,
    pos: usize,
    /// Character count of the text (position of "the end").
    end: usize,
    depth: usize,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number {v}"),
        Tok::Name(n) => format!("`{n}`"),
        Tok::Braced(n) => format!("`{{{n}}}`"),
        Tok::Op(c) => format!("`{c}`"),
        Tok::Open => "`(`".into(),
        Tok::Close => "`)`".into(),
        Tok::Comma => "`,`".into(),
    }
}

impl Parser {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.pos).map(|(_, t)| t)
    }

    fn here(&self) -> usize {
        self.toks.get(self.pos).map_or(self.end, |(p, _)| *p)
    }

    fn deeper(&mut self) -> Result<(), ParseError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err((
                self.here(),
                format!("nested deeper than {MAX_DEPTH} levels"),
            ));
        }
        Ok(())
    }

    /// sum := product (('+' | '-') product)*
    fn sum(&mut self) -> Result<String, ParseError> {
        let mut left = self.product()?;
        while let Some(Tok::Op(op @ ('+' | '-'))) = self.peek().cloned() {
            self.pos += 1;
            let right = self.product()?;
            left = format!("({left}{op}{right})");
        }
        Ok(left)
    }

    /// product := prefix (('*' | '/') prefix)*
    fn product(&mut self) -> Result<String, ParseError> {
        let mut left = self.prefix()?;
        while let Some(Tok::Op(op @ ('*' | '/'))) = self.peek().cloned() {
            self.pos += 1;
            let right = self.prefix()?;
            left = format!("({left}{op}{right})");
        }
        Ok(left)
    }

    /// prefix := ('-' | '+') prefix | power
    fn prefix(&mut self) -> Result<String, ParseError> {
        match self.peek() {
            Some(Tok::Op('-')) => {
                self.pos += 1;
                self.deeper()?;
                let operand = self.prefix()?;
                self.depth -= 1;
                Ok(format!("(-{operand})"))
            }
            Some(Tok::Op('+')) => {
                self.pos += 1;
                self.deeper()?;
                let operand = self.prefix()?;
                self.depth -= 1;
                Ok(operand)
            }
            _ => self.power(),
        }
    }

    /// power := primary ('^' prefix)?   (right-associative: the exponent is a prefix term)
    fn power(&mut self) -> Result<String, ParseError> {
        let base = self.primary()?;
        if let Some(Tok::Op('^')) = self.peek() {
            self.pos += 1;
            self.deeper()?;
            let exponent = self.prefix()?;
            self.depth -= 1;
            return Ok(format!("({base}^{exponent})"));
        }
        Ok(base)
    }

    fn expect_close(&mut self, open_at: usize) -> Result<(), ParseError> {
        match self.peek() {
            Some(Tok::Close) => {
                self.pos += 1;
                Ok(())
            }
            Some(t) => Err((
                self.here(),
                format!(
                    "expected `)` (for the `(` at character {}), found {}",
                    open_at + 1,
                    describe(t)
                ),
            )),
            None => Err((open_at, "`(` is never closed".into())),
        }
    }

    /// primary := number | name | {name} | '(' sum ')' | function call
    fn primary(&mut self) -> Result<String, ParseError> {
        let at = self.here();
        let Some((_, tok)) = self.toks.get(self.pos).cloned() else {
            return Err((self.end, "expected an operand at the end".into()));
        };
        self.pos += 1;
        match tok {
            Tok::Num(v) => Ok(format!("{v}")),
            Tok::Braced(n) => Ok(format!("{{{n}}}")),
            Tok::Open => {
                self.deeper()?;
                let inner = self.sum()?;
                self.expect_close(at)?;
                self.depth -= 1;
                Ok(format!("({inner})"))
            }
            Tok::Name(name) => self.name(at, name),
            other => Err((
                at,
                format!("expected an operand, found {}", describe(&other)),
            )),
        }
    }

    fn name(&mut self, at: usize, name: String) -> Result<String, ParseError> {
        let unary = UNARY_FUNCTIONS.contains(&name.as_str());
        let binary = BINARY_FUNCTIONS.contains(&name.as_str());
        let open = matches!(self.peek(), Some(Tok::Open));
        if !(unary || binary) {
            if open {
                return Err((
                    at,
                    format!(
                        "unknown function `{name}`; functions: {}, {}",
                        UNARY_FUNCTIONS.join(", "),
                        BINARY_FUNCTIONS.join(", ")
                    ),
                ));
            }
            return Ok(name);
        }
        if !open {
            if binary {
                return Err((at, format!("`{name}` needs parentheses: {name}(a, b)")));
            }
            // `sin x1^2`: the function applies to the prefix term after it.
            self.deeper()?;
            let operand = self.prefix()?;
            self.depth -= 1;
            return Ok(format!("{name}({operand})"));
        }
        let open_at = self.here();
        self.pos += 1;
        self.deeper()?;
        let mut args = vec![self.sum()?];
        while let Some(Tok::Comma) = self.peek() {
            self.pos += 1;
            args.push(self.sum()?);
        }
        self.expect_close(open_at)?;
        self.depth -= 1;
        let want = if unary { 1 } else { 2 };
        if args.len() != want {
            return Err((
                at,
                format!(
                    "`{name}` takes {want} argument{}, given {}",
                    if want == 1 { "" } else { "s" },
                    args.len()
                ),
            ));
        }
        Ok(format!("{name}({})", args.join(",")))
    }
}

/// The text exmex compiles: `text` fully parenthesised with ordinary precedence.
pub fn normalise(text: &str) -> Result<String, ParseError> {
    let toks = tokenize(text)?;
    let mut p = Parser {
        toks,
        pos: 0,
        end: text.chars().count(),
        depth: 0,
    };
    let out = p.sum()?;
    if let Some((at, t)) = p.toks.get(p.pos) {
        let message = match t {
            Tok::Close => "`)` without a matching `(`".to_string(),
            other => format!("expected an operator before {}", describe(other)),
        };
        return Err((*at, message));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_written_in_decimal_and_checked() {
        assert_eq!(normalise("1e12 + x1").unwrap(), "(1000000000000+x1)");
        assert_eq!(normalise("2.5E-3*t").unwrap(), "(0.0025*t)");
        assert_eq!(normalise("x1e2 + 3").unwrap(), "(x1e2+3)");
        assert_eq!(normalise("1.5e+2").unwrap(), "150");
        assert_eq!(normalise("sin(t) + e").unwrap(), "(sin(t)+e)");
        let (at, msg) = normalise("x1 + 1e400").unwrap_err();
        assert_eq!(at, 5);
        assert!(msg.contains("`1e400` is out of range"), "{msg}");
        assert!(normalise("1.2.3").unwrap_err().1.contains("malformed"));
    }

    #[test]
    fn structural_errors_have_positions() {
        assert_eq!(normalise("2 3").unwrap_err().0, 2);
        assert_eq!(normalise("x1 x2").unwrap_err().0, 3);
        assert!(normalise("foo(x1)")
            .unwrap_err()
            .1
            .contains("unknown function `foo`"));
        assert!(normalise("sin(1, 2)")
            .unwrap_err()
            .1
            .contains("takes 1 argument"));
        assert!(normalise("min 1").unwrap_err().1.contains("parentheses"));
        assert!(normalise(&"(".repeat(300))
            .unwrap_err()
            .1
            .contains("nested"));
        assert!(normalise(&"-".repeat(300))
            .unwrap_err()
            .1
            .contains("nested"));
    }
}
