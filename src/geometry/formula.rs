//! Formulas typed by a teacher: `"x^2 + y^2/4 + z^2 - 1"`.
//!
//! A formula is parsed once into a small *program* (postfix operations on a
//! stack) and then evaluated many times with different kinds of numbers,
//! chosen by what the caller needs to know:
//!
//! * `f64`: the value, to find where `f = 0` along a ray;
//! * [`Dual`]: the value **and its exact partial derivatives**
//!   (forward-mode automatic differentiation). A dual number carries
//!   `a + b1 e1 + b2 e2 + ...` where `ei ej = 0`; every operation applies the
//!   chain rule to the `b`s, so `f(x + e1, y + e2, z + e3)` yields
//!   `(f, df/dx, df/dy, df/dz)` with no step size and no truncation error.
//!   This is how the gradient normal of an implicit surface and the tangents
//!   `dP/du`, `dP/dv` of a parametric surface are computed;
//! * [`Interval`]: a range that surely contains every value `f` takes on a
//!   box. If the range excludes 0, the surface does not pass through the box,
//!   which lets the implicit-surface intersector skip empty space without
//!   assuming anything about how fast `f` changes.
//!
//! Grammar (usual precedence; `^` binds tighter than unary minus and is
//! right-associative, so `-x^2 = -(x^2)` and `2^3^2 = 2^9`):
//!
//! ```text
//! expr  := term (("+" | "-") term)*
//! term  := unary (("*" | "/") unary)*
//! unary := ("-" | "+") unary | power
//! power := atom ("^" unary)?
//! atom  := number | name | name "(" expr ("," expr)* ")" | "(" expr ")"
//! ```
//!
//! Names are the caller's variables (x, y, z or u, v) and the constants
//! `pi`, `tau` and `e`; functions are `sqrt sin cos tan exp ln log abs min
//! max` (`log` is the natural logarithm, like `ln`).
//!
//! A formula is bounded in work before it is evaluated even once: at most
//! [`MAX_FORMULA_CHARS`] characters and [`MAX_FORMULA_OPS`] operations
//! (see `docs/limits.md`), [`MAX_NESTING`] levels of nesting and a stack of
//! [`MAX_DEPTH`]. Messages quote at most [`EXCERPT_CHARS`] characters of
//! it ([`excerpt`]), so a 20 KB formula does not fill the screen.

use std::fmt;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The longest formula (implicit `f`, parametric `x`, `y`, `z`), in
/// characters.
///
/// A formula is evaluated for every step of every ray that meets its
/// surface, so its length is multiplied by millions. The formulas of a
/// lecture are one line (`x^2 + y^2 + z^2 - 1`); 4096 characters is a page.
pub const MAX_FORMULA_CHARS: usize = 4096;

/// The most operations a formula may have once parsed (numbers, variables,
/// `+ - * / ^`, function calls: the nodes of its expression tree).
///
/// The same reason as [`MAX_FORMULA_CHARS`], counted in work instead of
/// text: `x^2 + y^2 + z^2 - 1` is 10 operations, a torus about 20.
pub const MAX_FORMULA_OPS: usize = 512;

/// A formula that failed to parse, with the character position of the
/// problem (0-based, counted in characters of the formula text).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormulaError {
    /// Character offset inside the formula.
    pub position: usize,
    /// What is wrong.
    pub message: String,
    /// How to fix it.
    pub hint: String,
}

impl fmt::Display for FormulaError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at position {}: {}", self.position + 1, self.message)
    }
}

/// One-argument functions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// Square root.
    Sqrt,
    /// Sine (radians).
    Sin,
    /// Cosine (radians).
    Cos,
    /// Tangent (radians).
    Tan,
    /// e to the power.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
}

/// One step of a compiled formula (postfix order).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Push a constant.
    Const(f64),
    /// Push variable number `i`.
    Var(usize),
    /// Pop b, a; push a + b.
    Add,
    /// a - b
    Sub,
    /// a * b
    Mul,
    /// a / b
    Div,
    /// -a
    Neg,
    /// a ^ k for a whole number k (exact, and tight on intervals).
    PowI(i32),
    /// a ^ b in general, `exp(b ln a)` (a > 0).
    Pow,
    /// A one-argument function.
    Call(Func),
    /// min(a, b)
    Min,
    /// max(a, b)
    Max,
}

/// The deepest evaluation stack a formula may need; a formula that needs
/// more is rejected with a message.
pub const MAX_DEPTH: usize = 32;

/// The deepest nesting the parser follows (parentheses, arguments, signs,
/// exponents); deeper is rejected with a message, so the parser's own
/// recursion stays bounded.
pub const MAX_NESTING: usize = 64;

/// The most characters of a formula a message quotes.
pub const EXCERPT_CHARS: usize = 60;

/// At most [`EXCERPT_CHARS`] characters of `text` around character `at`
/// (0-based), with `...` where text was left out: what a message quotes of
/// a formula, so that the place of a problem is in the quote.
#[must_use]
pub fn excerpt(text: &str, at: usize) -> String {
    let n = text.chars().count();
    if n <= EXCERPT_CHARS {
        return text.to_string();
    }
    // A third before the place, the rest after it.
    let start = at.saturating_sub(EXCERPT_CHARS / 3).min(n - EXCERPT_CHARS);
    let end = start + EXCERPT_CHARS;
    let mut out = String::new();
    if start > 0 {
        out.push_str("...");
    }
    out.extend(text.chars().skip(start).take(EXCERPT_CHARS));
    if end < n {
        out.push_str("...");
    }
    out
}

/// A word or number of a formula, for a message: long ones are cut.
fn clip(s: &str) -> String {
    const MAX: usize = 24;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}...")
    }
}

/// A parsed formula.
#[derive(Clone, Debug, PartialEq)]
pub struct Formula {
    /// The text as written.
    pub text: String,
    /// The variable names, in the order values are passed to [`Formula::eval`].
    pub vars: Vec<String>,
    ops: Vec<Op>,
    depth: usize,
}

/// The numbers a formula can be evaluated with.
pub trait Number:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A constant.
    fn constant(c: f64) -> Self;
    /// `self^k`.
    #[must_use]
    fn powi(self, k: i32) -> Self;
    /// `self^e` for a general exponent.
    #[must_use]
    fn pow(self, e: Self) -> Self;
    /// A one-argument function.
    #[must_use]
    fn call(self, f: Func) -> Self;
    /// The smaller of two.
    #[must_use]
    fn min_of(self, o: Self) -> Self;
    /// The larger of two.
    #[must_use]
    fn max_of(self, o: Self) -> Self;
}

impl Number for f64 {
    fn constant(c: f64) -> Self {
        c
    }
    fn powi(self, k: i32) -> Self {
        // Small powers as products: exact, and no call into the runtime.
        match k {
            0 => 1.0,
            1 => self,
            2 => self * self,
            3 => self * self * self,
            4 => (self * self) * (self * self),
            _ => f64::powi(self, k),
        }
    }
    fn pow(self, e: Self) -> Self {
        self.powf(e)
    }
    fn call(self, f: Func) -> Self {
        match f {
            Func::Sqrt => self.sqrt(),
            Func::Sin => self.sin(),
            Func::Cos => self.cos(),
            Func::Tan => self.tan(),
            Func::Exp => self.exp(),
            Func::Ln => self.ln(),
            Func::Abs => self.abs(),
        }
    }
    fn min_of(self, o: Self) -> Self {
        self.min(o)
    }
    fn max_of(self, o: Self) -> Self {
        self.max(o)
    }
}

impl Formula {
    /// Parses `text` with the variables `vars` (e.g. `&["x", "y", "z"]`).
    ///
    /// # Errors
    /// The first problem, with its character position and a hint.
    pub fn parse(text: &str, vars: &[&str]) -> Result<Self, FormulaError> {
        // Refused before any work proportional to the text is done.
        let length = text.chars().count();
        if length > MAX_FORMULA_CHARS {
            return Err(FormulaError {
                position: MAX_FORMULA_CHARS,
                message: format!(
                    "the formula has {length} characters, more than the limit of {MAX_FORMULA_CHARS} \
                     (MAX_FORMULA_CHARS, see docs/limits.md)"
                ),
                hint: "a formula is evaluated millions of times per picture: shorten it \
                       (a lecture surface is one line, e.g. \"x^2 + y^2 + z^2 - 1\")"
                    .into(),
            });
        }
        let tokens = lex(text)?;
        let mut p = Parser {
            tokens: &tokens,
            at: 0,
            nesting: 0,
            vars,
            ops: Vec::new(),
            end: text.chars().count(),
        };
        if tokens.is_empty() {
            return Err(FormulaError {
                position: 0,
                message: "the formula is empty".into(),
                hint: "write an expression, e.g. \"x^2 + y^2 + z^2 - 1\"".into(),
            });
        }
        p.expr()?;
        if let Some(t) = tokens.get(p.at) {
            return Err(FormulaError {
                position: t.pos,
                message: format!("unexpected {}", t.kind.describe()),
                hint: "an operator (+ - * / ^) may be missing; write 2*x, not 2x".into(),
            });
        }
        if p.ops.len() > MAX_FORMULA_OPS {
            return Err(too_many_ops(0));
        }
        let depth = stack_depth(&p.ops);
        if depth > MAX_DEPTH {
            return Err(FormulaError {
                position: 0,
                message: format!("the formula is nested too deeply ({depth} levels)"),
                hint: format!("use at most {MAX_DEPTH} levels of nesting"),
            });
        }
        Ok(Self {
            text: text.to_string(),
            vars: vars.iter().map(|s| (*s).to_string()).collect(),
            ops: p.ops,
            depth,
        })
    }

    /// The compiled operations, in postfix order.
    #[must_use]
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// Evaluates the formula with `vars` (in the order given to
    /// [`Formula::parse`]; missing ones count as 0).
    #[must_use]
    pub fn eval<T: Number>(&self, vars: &[T]) -> T {
        // Most formulas need a shallow stack; a small one is cheaper to set up.
        if self.depth <= 8 {
            self.run::<T, 9>(vars)
        } else {
            self.run::<T, { MAX_DEPTH + 1 }>(vars)
        }
    }

    fn run<T: Number, const S: usize>(&self, vars: &[T]) -> T {
        let zero = T::constant(0.0);
        let mut stack = [zero; S];
        let mut sp = 0usize;
        for op in &self.ops {
            // The parser guarantees the stack depth; these `get`s only keep
            // a broken program from panicking.
            match *op {
                Op::Const(c) => {
                    stack[sp.min(S - 1)] = T::constant(c);
                    sp += 1;
                }
                Op::Var(i) => {
                    stack[sp.min(S - 1)] = vars.get(i).copied().unwrap_or(zero);
                    sp += 1;
                }
                Op::Neg | Op::PowI(_) | Op::Call(_) => {
                    let a = &mut stack[sp.saturating_sub(1)];
                    *a = match *op {
                        Op::Neg => -*a,
                        Op::PowI(k) => a.powi(k),
                        Op::Call(f) => a.call(f),
                        _ => *a,
                    };
                }
                _ => {
                    sp = sp.saturating_sub(1);
                    let b = stack[sp];
                    let a = &mut stack[sp.saturating_sub(1)];
                    *a = match *op {
                        Op::Add => *a + b,
                        Op::Sub => *a - b,
                        Op::Mul => *a * b,
                        Op::Div => *a / b,
                        Op::Pow => a.pow(b),
                        Op::Min => a.min_of(b),
                        Op::Max => a.max_of(b),
                        _ => *a,
                    };
                }
            }
        }
        stack[0]
    }
}

/// The error for a formula of more than [`MAX_FORMULA_OPS`] operations,
/// found at character `position`.
fn too_many_ops(position: usize) -> FormulaError {
    FormulaError {
        position,
        message: format!(
            "the formula has more than {MAX_FORMULA_OPS} operations, the limit \
             (MAX_FORMULA_OPS, see docs/limits.md)"
        ),
        hint: "every operation is done millions of times per picture: simplify the formula \
               (x^2 + y^2 + z^2 - 1 has 10 operations)"
            .into(),
    }
}

fn stack_depth(ops: &[Op]) -> usize {
    let (mut d, mut max) = (0usize, 0usize);
    for op in ops {
        match op {
            Op::Const(_) | Op::Var(_) => d += 1,
            Op::Neg | Op::PowI(_) | Op::Call(_) => {}
            _ => d = d.saturating_sub(1),
        }
        max = max.max(d);
    }
    max
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Sym(char),
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("number {}", clip(&v.to_string())),
            Tok::Name(n) => format!("name \"{}\"", clip(n)),
            Tok::Sym(c) => format!("'{c}'"),
        }
    }
}

struct Token {
    kind: Tok,
    pos: usize,
}

fn lex(text: &str) -> Result<Vec<Token>, FormulaError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            // An exponent: 1e-3, 2.5E+4.
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    while j < chars.len() && chars[j].is_ascii_digit() {
                        j += 1;
                    }
                    i = j;
                }
            }
            let s: String = chars[start..i].iter().collect();
            let v: f64 = s
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| FormulaError {
                    position: start,
                    message: format!("\"{}\" is not a finite number", clip(&s)),
                    hint: "write numbers like 2, 0.5 or 1e-3 (at most about 1.8e308)".into(),
                })?;
            out.push(Token {
                kind: Tok::Num(v),
                pos: start,
            });
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token {
                kind: Tok::Name(chars[start..i].iter().collect()),
                pos: start,
            });
        } else if "+-*/^(),".contains(c) {
            out.push(Token {
                kind: Tok::Sym(c),
                pos: i,
            });
            i += 1;
        } else {
            return Err(FormulaError {
                position: i,
                message: format!("unexpected character '{c}'"),
                hint: "formulas use numbers, variables, + - * / ^, parentheses and functions like sqrt(...)".into(),
            });
        }
    }
    Ok(out)
}

struct Parser<'a> {
    tokens: &'a [Token],
    at: usize,
    nesting: usize,
    vars: &'a [&'a str],
    ops: Vec<Op>,
    end: usize,
}

const FUNCS: [(&str, Func); 8] = [
    ("sqrt", Func::Sqrt),
    ("sin", Func::Sin),
    ("cos", Func::Cos),
    ("tan", Func::Tan),
    ("exp", Func::Exp),
    ("ln", Func::Ln),
    ("log", Func::Ln),
    ("abs", Func::Abs),
];

impl Parser<'_> {
    fn peek_sym(&self, c: char) -> bool {
        matches!(self.tokens.get(self.at), Some(Token { kind: Tok::Sym(s), .. }) if *s == c)
    }
    fn pos(&self) -> usize {
        self.tokens.get(self.at).map_or(self.end, |t| t.pos)
    }
    fn expect(&mut self, c: char, hint: &str) -> Result<(), FormulaError> {
        if self.peek_sym(c) {
            self.at += 1;
            Ok(())
        } else {
            let found = self.tokens.get(self.at).map_or_else(
                || "the end of the formula".to_string(),
                |t| t.kind.describe(),
            );
            Err(FormulaError {
                position: self.pos(),
                message: format!("expected '{c}', found {found}"),
                hint: hint.into(),
            })
        }
    }
    fn expr(&mut self) -> Result<(), FormulaError> {
        self.term()?;
        loop {
            if self.peek_sym('+') {
                self.at += 1;
                self.term()?;
                self.ops.push(Op::Add);
            } else if self.peek_sym('-') {
                self.at += 1;
                self.term()?;
                self.ops.push(Op::Sub);
            } else {
                return Ok(());
            }
        }
    }
    fn term(&mut self) -> Result<(), FormulaError> {
        self.unary()?;
        loop {
            if self.peek_sym('*') {
                self.at += 1;
                self.unary()?;
                self.ops.push(Op::Mul);
            } else if self.peek_sym('/') {
                self.at += 1;
                self.unary()?;
                self.ops.push(Op::Div);
            } else {
                return Ok(());
            }
        }
    }
    fn unary(&mut self) -> Result<(), FormulaError> {
        // Every level of nesting (parentheses, function arguments, unary
        // signs, exponents) passes through here: bound the recursion so a
        // pathological formula gets a message, not a stack overflow.
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(FormulaError {
                position: self.pos(),
                message: format!("the formula is nested more than {MAX_NESTING} levels deep"),
                hint: "simplify the formula: fewer nested parentheses, signs or powers".into(),
            });
        }
        let r = self.unary_inner();
        self.nesting -= 1;
        r
    }
    fn unary_inner(&mut self) -> Result<(), FormulaError> {
        if self.peek_sym('-') {
            self.at += 1;
            self.unary()?;
            self.ops.push(Op::Neg);
            Ok(())
        } else if self.peek_sym('+') {
            self.at += 1;
            self.unary()
        } else {
            self.power()
        }
    }
    fn power(&mut self) -> Result<(), FormulaError> {
        self.atom()?;
        if self.peek_sym('^') {
            self.at += 1;
            let before = self.ops.len();
            self.unary()?;
            // A whole-number constant exponent (possibly negated) becomes
            // PowI: exact, defined for negative bases, tight on intervals.
            let k = match &self.ops[before..] {
                [Op::Const(c)] => Some(*c),
                [Op::Const(c), Op::Neg] => Some(-*c),
                _ => None,
            };
            match k {
                Some(k) if k.fract() == 0.0 && k.abs() <= f64::from(i32::MAX) => {
                    self.ops.truncate(before);
                    self.ops.push(Op::PowI(k as i32));
                }
                _ => self.ops.push(Op::Pow),
            }
        }
        Ok(())
    }
    fn atom(&mut self) -> Result<(), FormulaError> {
        let pos = self.pos();
        // Every operation belongs to an atom, or follows one: counting
        // here stops a long formula where it passes the limit.
        if self.ops.len() >= MAX_FORMULA_OPS {
            return Err(too_many_ops(pos));
        }
        let Some(tok) = self.tokens.get(self.at) else {
            return Err(FormulaError {
                position: pos,
                message: "the formula ends too early".into(),
                hint: "a number, a variable or '(' is missing at the end".into(),
            });
        };
        self.at += 1;
        match &tok.kind {
            Tok::Num(v) => {
                self.ops.push(Op::Const(*v));
                Ok(())
            }
            Tok::Sym('(') => {
                self.expr()?;
                self.expect(')', "close every '(' with a ')'")
            }
            Tok::Name(name) => self.name(name, pos),
            Tok::Sym(c) => Err(FormulaError {
                position: pos,
                message: format!("unexpected '{c}'"),
                hint: "a number, a variable or '(' is expected here".into(),
            }),
        }
    }
    fn name(&mut self, name: &str, pos: usize) -> Result<(), FormulaError> {
        if let Some(i) = self.vars.iter().position(|v| *v == name) {
            self.ops.push(Op::Var(i));
            return Ok(());
        }
        let constant = match name {
            "pi" => Some(std::f64::consts::PI),
            "tau" => Some(std::f64::consts::TAU),
            "e" => Some(std::f64::consts::E),
            _ => None,
        };
        if let Some(c) = constant {
            self.ops.push(Op::Const(c));
            return Ok(());
        }
        let func = FUNCS.iter().find(|(n, _)| *n == name).map(|(_, f)| *f);
        let two = match name {
            "min" => Some(Op::Min),
            "max" => Some(Op::Max),
            _ => None,
        };
        if func.is_none() && two.is_none() {
            return Err(FormulaError {
                position: pos,
                message: format!("unknown name \"{}\"", clip(name)),
                hint: format!(
                    "variables here: {}; constants: pi, tau, e; functions: sqrt, sin, cos, tan, exp, ln, abs, min, max",
                    self.vars.join(", ")
                ),
            });
        }
        self.expect('(', &format!("write {name}(...)"))?;
        self.expr()?;
        if let Some(op) = two {
            self.expect(',', &format!("{name} takes two arguments: {name}(a, b)"))?;
            self.expr()?;
            self.ops.push(op);
        } else if let Some(f) = func {
            self.ops.push(Op::Call(f));
        }
        self.expect(')', "close every '(' with a ')'")
    }
}

/// A dual number `v + sum d[i] e_i` with `e_i e_j = 0`: the value and the
/// `N` partial derivatives travel together through every operation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual<const N: usize> {
    /// The value.
    pub v: f64,
    /// The partial derivatives.
    pub d: [f64; N],
}

impl<const N: usize> Dual<N> {
    /// The variable number `i` with value `v` (derivative 1 along `e_i`).
    #[must_use]
    pub fn var(v: f64, i: usize) -> Self {
        let mut d = [0.0; N];
        if let Some(x) = d.get_mut(i) {
            *x = 1.0;
        }
        Self { v, d }
    }
    /// The chain rule: `g(self)` with `g'(self.v) = slope`.
    fn chain(self, v: f64, slope: f64) -> Self {
        Self {
            v,
            d: self.d.map(|x| x * slope),
        }
    }
}

impl<const N: usize> Add for Dual<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        let mut d = self.d;
        for (a, b) in d.iter_mut().zip(o.d) {
            *a += b;
        }
        Self { v: self.v + o.v, d }
    }
}
impl<const N: usize> Sub for Dual<N> {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        self + (-o)
    }
}
impl<const N: usize> Neg for Dual<N> {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: self.d.map(|x| -x),
        }
    }
}
impl<const N: usize> Mul for Dual<N> {
    type Output = Self;
    /// `(a + a' e)(b + b' e) = ab + (a' b + a b') e`: the product rule.
    fn mul(self, o: Self) -> Self {
        let mut d = [0.0; N];
        for (i, x) in d.iter_mut().enumerate() {
            *x = self.d[i] * o.v + self.v * o.d[i];
        }
        Self { v: self.v * o.v, d }
    }
}
impl<const N: usize> Div for Dual<N> {
    type Output = Self;
    /// The quotient rule `(a/b)' = (a' b - a b') / b^2`.
    fn div(self, o: Self) -> Self {
        let mut d = [0.0; N];
        let b2 = o.v * o.v;
        for (i, x) in d.iter_mut().enumerate() {
            *x = (self.d[i] * o.v - self.v * o.d[i]) / b2;
        }
        Self { v: self.v / o.v, d }
    }
}

impl<const N: usize> Number for Dual<N> {
    fn constant(c: f64) -> Self {
        Self { v: c, d: [0.0; N] }
    }
    fn powi(self, k: i32) -> Self {
        // d(x^k) = k x^(k-1) dx; k = 0 has derivative 0 even at x = 0.
        let slope = if k == 0 {
            0.0
        } else {
            f64::from(k) * Number::powi(self.v, k - 1)
        };
        self.chain(Number::powi(self.v, k), slope)
    }
    fn pow(self, e: Self) -> Self {
        // a^b = exp(b ln a)
        (e * self.call(Func::Ln)).call(Func::Exp)
    }
    fn call(self, f: Func) -> Self {
        let x = self.v;
        match f {
            Func::Sqrt => {
                let s = x.sqrt();
                self.chain(s, 0.5 / s)
            }
            Func::Sin => self.chain(x.sin(), x.cos()),
            Func::Cos => self.chain(x.cos(), -x.sin()),
            Func::Tan => {
                let t = x.tan();
                self.chain(t, 1.0 + t * t)
            }
            Func::Exp => {
                let e = x.exp();
                self.chain(e, e)
            }
            Func::Ln => self.chain(x.ln(), 1.0 / x),
            Func::Abs => self.chain(x.abs(), if x < 0.0 { -1.0 } else { 1.0 }),
        }
    }
    fn min_of(self, o: Self) -> Self {
        if o.v < self.v { o } else { self }
    }
    fn max_of(self, o: Self) -> Self {
        if o.v > self.v { o } else { self }
    }
}

/// A closed range `[lo, hi]` of reals; NaN bounds mean "undefined here"
/// (e.g. `sqrt` of a range that is wholly negative).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// `[lo, hi]` (the bounds are sorted).
    #[must_use]
    pub fn new(a: f64, b: f64) -> Self {
        if b < a {
            Self { lo: b, hi: a }
        } else {
            Self { lo: a, hi: b }
        }
    }
    /// Every real.
    #[must_use]
    pub fn entire() -> Self {
        Self {
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
        }
    }
    fn undefined() -> Self {
        Self {
            lo: f64::NAN,
            hi: f64::NAN,
        }
    }
    /// Whether 0 may be a value (false when undefined).
    #[must_use]
    pub fn contains_zero(self) -> bool {
        // Widened by a few ulps so that rounding in the bounds can never
        // rule out a true zero.
        let pad = (self.lo.abs() + self.hi.abs()) * 1e-12;
        self.lo - pad <= 0.0 && self.hi + pad >= 0.0
    }
    fn of4(a: f64, b: f64, c: f64, d: f64) -> Self {
        if [a, b, c, d].iter().any(|x| x.is_nan()) {
            // 0 * infinity: nothing is known.
            return Self::entire();
        }
        Self {
            lo: a.min(b).min(c).min(d),
            hi: a.max(b).max(c).max(d),
        }
    }
    fn monotone(self, f: impl Fn(f64) -> f64) -> Self {
        Self::new(f(self.lo), f(self.hi))
    }
    fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }
    /// The range of `sin` over `self`.
    fn sin(self) -> Self {
        use std::f64::consts::{FRAC_PI_2, TAU};
        if !(self.hi - self.lo < TAU) {
            return Self::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.sin(), self.hi.sin());
        let mut r = Self::new(a, b);
        // A peak at pi/2 + 2k pi or a trough at -pi/2 + 2k pi inside?
        let k = ((self.lo - FRAC_PI_2) / TAU).ceil();
        if self.contains(FRAC_PI_2 + k * TAU) {
            r.hi = 1.0;
        }
        let k = ((self.lo + FRAC_PI_2) / TAU).ceil();
        if self.contains(-FRAC_PI_2 + k * TAU) {
            r.lo = -1.0;
        }
        r
    }
}

impl Add for Interval {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.lo + o.lo, self.hi + o.hi)
    }
}
impl Sub for Interval {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.lo - o.hi, self.hi - o.lo)
    }
}
impl Neg for Interval {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.hi, -self.lo)
    }
}
impl Mul for Interval {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::of4(
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        )
    }
}
impl Div for Interval {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        if o.contains(0.0) || o.lo.is_nan() {
            Self::entire()
        } else {
            self * Self::new(1.0 / o.lo, 1.0 / o.hi)
        }
    }
}

impl Number for Interval {
    fn constant(c: f64) -> Self {
        Self { lo: c, hi: c }
    }
    fn powi(self, k: i32) -> Self {
        if k == 0 {
            return Self::constant(1.0);
        }
        if k == 1 {
            return self;
        }
        if k < 0 {
            return Self::constant(1.0) / self.powi(-k);
        }
        if k % 2 == 0 {
            let (a, b) = (Number::powi(self.lo, k), Number::powi(self.hi, k));
            if self.contains(0.0) {
                Self::new(0.0, a.max(b))
            } else {
                Self::new(a, b)
            }
        } else {
            self.monotone(|x| Number::powi(x, k))
        }
    }
    fn pow(self, e: Self) -> Self {
        (e * self.call(Func::Ln)).call(Func::Exp)
    }
    fn call(self, f: Func) -> Self {
        match f {
            Func::Sqrt => {
                if self.hi < 0.0 {
                    Self::undefined()
                } else {
                    Self::new(self.lo.max(0.0).sqrt(), self.hi.sqrt())
                }
            }
            Func::Sin => self.sin(),
            Func::Cos => (self + Self::constant(std::f64::consts::FRAC_PI_2)).sin(),
            Func::Tan => {
                use std::f64::consts::{FRAC_PI_2, PI};
                // Monotone between asymptotes at pi/2 + k pi.
                let k = ((self.lo - FRAC_PI_2) / PI).ceil();
                if !(self.hi - self.lo < PI) || self.contains(FRAC_PI_2 + k * PI) {
                    Self::entire()
                } else {
                    self.monotone(f64::tan)
                }
            }
            Func::Exp => self.monotone(f64::exp),
            Func::Ln => {
                if self.hi <= 0.0 {
                    Self::undefined()
                } else {
                    Self::new(self.lo.max(0.0).ln(), self.hi.ln())
                }
            }
            Func::Abs => {
                if self.contains(0.0) {
                    Self::new(0.0, self.lo.abs().max(self.hi.abs()))
                } else {
                    self.monotone(f64::abs)
                }
            }
        }
    }
    fn min_of(self, o: Self) -> Self {
        Self::new(self.lo.min(o.lo), self.hi.min(o.hi))
    }
    fn max_of(self, o: Self) -> Self {
        Self::new(self.lo.max(o.lo), self.hi.max(o.hi))
    }
}

impl Interval {
    /// The smallest interval holding both.
    #[must_use]
    pub fn hull(self, o: Self) -> Self {
        Self::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }
    /// Whether every value is of one strict sign (0 excluded).
    #[must_use]
    pub fn excludes_zero(self) -> bool {
        !self.contains_zero()
    }
}

/// An interval value together with an interval bound on its derivative
/// along one direction: first-order automatic differentiation on
/// intervals. For a ray `P(t) = O + t D`, evaluating `f` on `X(t) = [x(a),
/// x(b)] + D_x e` bounds both `g(t) = f(P(t))` and `g'(t) = grad f . D` over
/// a piece `[a, b]`. If `g'` keeps one sign the piece holds at most one
/// root (and no subdivision is needed); otherwise the *centred form*
/// `g(m) + g'([a, b]) ([a, b] - m)` bounds `g` much more tightly than the
/// plain interval once the piece is small.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slope {
    /// Bounds of the value.
    pub v: Interval,
    /// Bounds of the derivative.
    pub d: Interval,
}

impl Slope {
    /// A variable ranging over `v` whose derivative along the ray is `d`.
    #[must_use]
    pub fn var(v: Interval, d: f64) -> Self {
        Self {
            v,
            d: Interval::constant(d),
        }
    }
}

impl Add for Slope {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d: self.d + o.d,
        }
    }
}
impl Sub for Slope {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self {
            v: self.v - o.v,
            d: self.d - o.d,
        }
    }
}
impl Neg for Slope {
    type Output = Self;
    fn neg(self) -> Self {
        Self {
            v: -self.v,
            d: -self.d,
        }
    }
}
impl Mul for Slope {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
        }
    }
}
impl Div for Slope {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        Self {
            v: self.v / o.v,
            d: (self.d * o.v - self.v * o.d) / o.v.powi(2),
        }
    }
}

impl Number for Slope {
    fn constant(c: f64) -> Self {
        Self {
            v: Interval::constant(c),
            d: Interval::constant(0.0),
        }
    }
    fn powi(self, k: i32) -> Self {
        let d = if k == 0 {
            Interval::constant(0.0)
        } else {
            Interval::constant(f64::from(k)) * self.v.powi(k - 1) * self.d
        };
        Self {
            v: self.v.powi(k),
            d,
        }
    }
    fn pow(self, e: Self) -> Self {
        (e * self.call(Func::Ln)).call(Func::Exp)
    }
    fn call(self, f: Func) -> Self {
        let v = self.v.call(f);
        let slope = match f {
            Func::Sqrt => Interval::constant(0.5) / v,
            Func::Sin => self.v.call(Func::Cos),
            Func::Cos => -self.v.call(Func::Sin),
            Func::Tan => Interval::constant(1.0) + v.powi(2),
            Func::Exp => v,
            Func::Ln => Interval::constant(1.0) / self.v,
            Func::Abs => {
                if self.v.lo >= 0.0 {
                    Interval::constant(1.0)
                } else if self.v.hi <= 0.0 {
                    Interval::constant(-1.0)
                } else {
                    Interval::new(-1.0, 1.0)
                }
            }
        };
        Self {
            v,
            d: self.d * slope,
        }
    }
    fn min_of(self, o: Self) -> Self {
        let d = if self.v.hi < o.v.lo {
            self.d
        } else if o.v.hi < self.v.lo {
            o.d
        } else {
            self.d.hull(o.d)
        };
        Self {
            v: self.v.min_of(o.v),
            d,
        }
    }
    fn max_of(self, o: Self) -> Self {
        let d = if self.v.lo > o.v.hi {
            self.d
        } else if o.v.lo > self.v.hi {
            o.d
        } else {
            self.d.hull(o.d)
        };
        Self {
            v: self.v.max_of(o.v),
            d,
        }
    }
}
