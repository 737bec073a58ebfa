//! `keep_trajectories`: which runs also write their full `simulate` outputs —
//! `{ first = N }`, or `{ where = "finish == 'failed' and max_abs_roll_deg > 30" }`, a small
//! typed predicate over a row's columns (comparisons joined by `and`/`or`, `and` binding
//! tighter; numbers compare as numbers, quoted strings as text).

/// A comparison operator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// A literal.
#[derive(Debug, Clone, PartialEq)]
pub enum Literal {
    Number(f64),
    Text(String),
}

/// A predicate: an `or` of `and`s of comparisons.
#[derive(Debug, Clone, PartialEq)]
pub struct Predicate {
    pub any: Vec<Vec<(String, Op, Literal)>>,
}

/// A value of a row's column, for the predicate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    Number(Option<f64>),
    Text(Option<&'a str>),
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Name(String),
    Op(Op),
    Lit(Literal),
    And,
    Or,
}

fn tokens(text: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '\'' || c == '"' {
            let end = chars[i + 1..]
                .iter()
                .position(|&d| d == c)
                .ok_or_else(|| format!("unterminated string starting at column {}", i + 1))?;
            out.push(Token::Lit(Literal::Text(
                chars[i + 1..i + 1 + end].iter().collect(),
            )));
            i += end + 2;
        } else if "=!<>".contains(c) {
            let two: String = chars[i..(i + 2).min(chars.len())].iter().collect();
            let (op, len) = match two.as_str() {
                "==" => (Op::Eq, 2),
                "!=" => (Op::Ne, 2),
                "<=" => (Op::Le, 2),
                ">=" => (Op::Ge, 2),
                _ if c == '<' => (Op::Lt, 1),
                _ if c == '>' => (Op::Gt, 1),
                _ => {
                    return Err(format!(
                        "unknown operator at column {} (use == != < <= > >=)",
                        i + 1
                    ))
                }
            };
            out.push(Token::Op(op));
            i += len;
        } else if c.is_ascii_digit() || c == '-' || c == '+' || c == '.' {
            let end = (i..chars.len())
                .find(|&j| !(chars[j].is_ascii_alphanumeric() || "+-.".contains(chars[j])))
                .unwrap_or(chars.len());
            let word: String = chars[i..end].iter().collect();
            let v = word
                .parse::<f64>()
                .map_err(|_| format!("`{word}` at column {} is not a number", i + 1))?;
            out.push(Token::Lit(Literal::Number(v)));
            i = end;
        } else if c.is_alphabetic() || c == '_' {
            let end = (i..chars.len())
                .find(|&j| !(chars[j].is_alphanumeric() || "_.[]".contains(chars[j])))
                .unwrap_or(chars.len());
            let word: String = chars[i..end].iter().collect();
            out.push(match word.as_str() {
                "and" => Token::And,
                "or" => Token::Or,
                _ => Token::Name(word),
            });
            i = end;
        } else {
            return Err(format!("unexpected `{c}` at column {}", i + 1));
        }
    }
    Ok(out)
}

impl Predicate {
    /// Parses a predicate; `columns` are the names it may use.
    pub fn parse(text: &str, columns: &[&str]) -> Result<Predicate, String> {
        let tokens = tokens(text)?;
        let mut any = vec![Vec::new()];
        let mut it = tokens.into_iter().peekable();
        loop {
            let (name, op, lit) =
                match (it.next(), it.next(), it.next()) {
                    (Some(Token::Name(n)), Some(Token::Op(o)), Some(Token::Lit(l))) => (n, o, l),
                    _ => return Err(
                        "expected comparisons such as `finish == 'failed'` or `distance > 50`, \
                         joined by `and` / `or`"
                            .into(),
                    ),
                };
            if !columns.contains(&name.as_str()) {
                return Err(format!(
                    "no column `{name}` (columns: {})",
                    columns.join(", ")
                ));
            }
            if matches!(lit, Literal::Text(_)) && !matches!(op, Op::Eq | Op::Ne) {
                return Err(format!("`{name}`: text compares only with == and !="));
            }
            any.last_mut().expect("never empty").push((name, op, lit));
            match it.next() {
                None => break,
                Some(Token::And) => {}
                Some(Token::Or) => any.push(Vec::new()),
                Some(_) => return Err("expected `and` or `or` between comparisons".into()),
            }
        }
        Ok(Predicate { any })
    }

    /// Whether a row satisfies it; `get` gives a column's value. An absent value satisfies
    /// only `!=`.
    pub fn eval<'a>(&self, get: impl Fn(&str) -> Value<'a>) -> bool {
        self.any.iter().any(|all| {
            all.iter().all(|(name, op, lit)| match (get(name), lit) {
                (Value::Number(Some(x)), Literal::Number(y)) => compare(x.partial_cmp(y), *op),
                (Value::Text(Some(x)), Literal::Text(y)) => compare(Some(x.cmp(y.as_str())), *op),
                (Value::Number(_), Literal::Text(_)) | (Value::Text(_), Literal::Number(_)) => {
                    *op == Op::Ne
                }
                _ => *op == Op::Ne,
            })
        })
    }

    /// Checks that every comparison's literal fits its column's type (`number(name)`: whether
    /// the column holds numbers).
    pub fn check_types(&self, number: impl Fn(&str) -> bool) -> Result<(), String> {
        for (name, _, lit) in self.any.iter().flatten() {
            match (number(name), lit) {
                (true, Literal::Text(t)) => {
                    return Err(format!("`{name}` holds numbers, not text like '{t}'"))
                }
                (false, Literal::Number(x)) => {
                    return Err(format!("`{name}` holds text: quote the value ('{x}')"))
                }
                _ => {}
            }
        }
        Ok(())
    }
}

fn compare(ordering: Option<std::cmp::Ordering>, op: Op) -> bool {
    use std::cmp::Ordering::*;
    match (ordering, op) {
        (None, Op::Ne) => true,
        (None, _) => false,
        (Some(o), Op::Eq) => o == Equal,
        (Some(o), Op::Ne) => o != Equal,
        (Some(o), Op::Lt) => o == Less,
        (Some(o), Op::Le) => o != Greater,
        (Some(o), Op::Gt) => o == Greater,
        (Some(o), Op::Ge) => o != Less,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COLUMNS: &[&str] = &["finish", "distance", "rover.m_payload"];

    fn row(name: &str) -> Value<'static> {
        match name {
            "finish" => Value::Text(Some("failed")),
            "distance" => Value::Number(Some(42.0)),
            _ => Value::Number(None),
        }
    }

    #[test]
    fn predicates_parse_and_evaluate() {
        let p = |t: &str| Predicate::parse(t, COLUMNS).unwrap().eval(row);
        assert!(p("finish == 'failed'"));
        assert!(!p("finish == \"reached_end\""));
        assert!(p("distance > 40 and finish != 'at_rest'"));
        assert!(p("distance < 1 or finish == 'failed'"));
        assert!(!p("distance >= 42.5"));
        assert!(!p("rover.m_payload > 1"), "absent values satisfy only !=");
        assert!(p("rover.m_payload != 1"));
    }

    #[test]
    fn bad_predicates_say_why() {
        for (text, why) in [
            ("finish = 'failed'", "operator"),
            ("finsh == 'failed'", "no column `finsh`"),
            ("finish == 'failed", "unterminated"),
            ("distance >", "expected comparisons"),
            ("finish < 'x'", "only with =="),
            ("distance > 1 distance < 3", "`and` or `or`"),
        ] {
            let e = Predicate::parse(text, COLUMNS).unwrap_err();
            assert!(e.contains(why), "{text}: {e}");
        }
        let p = Predicate::parse("finish == 3", COLUMNS).unwrap();
        assert!(p.check_types(|n| n != "finish").is_err());
    }
}
