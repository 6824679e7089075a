//! The constant expressions a camera statement's values are written in: numbers, vectors
//! `<a, b, c>`, `x`/`y`/`z`/`pi`, `+ - * /`, parentheses, `.x`/`.y`/`.z`, a few pure functions,
//! `image_width`/`image_height` (kept symbolic: the image size is the projection's), and
//! identifiers the text binds exactly once at top level (`fold::Bindings`), read from their
//! declaration. Anything else is an error naming what could not be read: this reads constants
//! from the text, it is no SDL evaluator, and a value it is unsure of must not be guessed.

use super::super::analysis::lexer::{SourceFile, Tk};
use super::super::fold::Bindings;

/// How deep identifiers may refer to identifiers (a guard against cycles).
const MAX_DEPTH: usize = 32;

/// A value: POV-Ray's floats and 3-vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Value {
    Float(f64),
    Vector([f64; 3]),
}

impl Value {
    /// As a vector, a float promoted as POV-Ray's `Parse_Vector` promotes it.
    pub fn vector(self) -> [f64; 3] {
        match self {
            Value::Float(f) => [f; 3],
            Value::Vector(v) => v,
        }
    }

    pub fn float(self) -> Result<f64, String> {
        match self {
            Value::Float(f) => Ok(f),
            Value::Vector(_) => Err("a vector where a number is needed".into()),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Func {
    Abs,
    Sqrt,
    Pow,
    Sin,
    Cos,
    Tan,
    Radians,
    Degrees,
    Vlength,
    Vnormalize,
    Vcross,
    Vdot,
}

impl Func {
    fn named(name: &str) -> Option<(Func, usize)> {
        Some(match name {
            "abs" => (Func::Abs, 1),
            "sqrt" => (Func::Sqrt, 1),
            "pow" => (Func::Pow, 2),
            "sin" => (Func::Sin, 1),
            "cos" => (Func::Cos, 1),
            "tan" => (Func::Tan, 1),
            "radians" => (Func::Radians, 1),
            "degrees" => (Func::Degrees, 1),
            "vlength" => (Func::Vlength, 1),
            "vnormalize" => (Func::Vnormalize, 1),
            "vcross" => (Func::Vcross, 2),
            "vdot" => (Func::Vdot, 2),
            _ => return None,
        })
    }
}

/// A constant expression, identifiers already replaced by their declarations.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Expr {
    Num(f64),
    Vector(Box<[Expr; 3]>),
    ImageWidth,
    ImageHeight,
    Neg(Box<Expr>),
    /// `+ - * /`.
    Op(u8, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
    /// `.x`, `.y`, `.z`.
    Component(Box<Expr>, usize),
}

fn finite(v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err("a value that is not a finite number".into())
    }
}

fn length(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

impl Expr {
    /// The value for an image of `width` x `height` pixels.
    pub fn eval(&self, width: f64, height: f64) -> Result<Value, String> {
        let v = match self {
            Expr::Num(n) => Value::Float(*n),
            Expr::ImageWidth => Value::Float(width),
            Expr::ImageHeight => Value::Float(height),
            Expr::Vector(c) => {
                let mut v = [0.0; 3];
                for (k, e) in c.iter().enumerate() {
                    v[k] = e.eval(width, height)?.float()?;
                }
                Value::Vector(v)
            }
            Expr::Neg(e) => match e.eval(width, height)? {
                Value::Float(f) => Value::Float(-f),
                Value::Vector(v) => Value::Vector(v.map(|c| -c)),
            },
            Expr::Op(op, a, b) => {
                let (a, b) = (a.eval(width, height)?, b.eval(width, height)?);
                let f = |x: f64, y: f64| -> Result<f64, String> {
                    match op {
                        b'+' => Ok(x + y),
                        b'-' => Ok(x - y),
                        b'*' => Ok(x * y),
                        _ if y == 0.0 => Err("a division by zero".into()),
                        _ => Ok(x / y),
                    }
                };
                match (a, b) {
                    (Value::Float(x), Value::Float(y)) => Value::Float(finite(f(x, y)?)?),
                    _ => {
                        let (a, b) = (a.vector(), b.vector());
                        let mut v = [0.0; 3];
                        for k in 0..3 {
                            v[k] = finite(f(a[k], b[k])?)?;
                        }
                        Value::Vector(v)
                    }
                }
            }
            Expr::Component(e, k) => Value::Float(e.eval(width, height)?.vector()[*k]),
            Expr::Call(func, args) => {
                let a: Vec<Value> = args
                    .iter()
                    .map(|e| e.eval(width, height))
                    .collect::<Result<_, _>>()?;
                call(*func, &a)?
            }
        };
        match v {
            Value::Float(f) => Ok(Value::Float(finite(f)?)),
            Value::Vector(c) => {
                for f in c {
                    finite(f)?;
                }
                Ok(v)
            }
        }
    }
}

fn call(func: Func, a: &[Value]) -> Result<Value, String> {
    let f = |k: usize| a[k].float();
    let v = |k: usize| a[k].vector();
    Ok(match func {
        Func::Abs => Value::Float(f(0)?.abs()),
        Func::Sqrt if f(0)? < 0.0 => return Err("the square root of a negative number".into()),
        Func::Sqrt => Value::Float(f(0)?.sqrt()),
        Func::Pow => Value::Float(f(0)?.powf(f(1)?)),
        Func::Sin => Value::Float(f(0)?.sin()),
        Func::Cos => Value::Float(f(0)?.cos()),
        Func::Tan => Value::Float(f(0)?.tan()),
        Func::Radians => Value::Float(f(0)?.to_radians()),
        Func::Degrees => Value::Float(f(0)?.to_degrees()),
        Func::Vlength => Value::Float(length(v(0))),
        Func::Vnormalize => {
            let l = length(v(0));
            if l == 0.0 {
                return Err("vnormalize of a zero vector".into());
            }
            Value::Vector(v(0).map(|c| c / l))
        }
        Func::Vcross => {
            let (p, q) = (v(0), v(1));
            Value::Vector([
                p[1] * q[2] - p[2] * q[1],
                p[2] * q[0] - p[0] * q[2],
                p[0] * q[1] - p[1] * q[0],
            ])
        }
        Func::Vdot => {
            let (p, q) = (v(0), v(1));
            Value::Float(p[0] * q[0] + p[1] * q[1] + p[2] * q[2])
        }
    })
}

/// Reads expressions from the scene's files.
pub(crate) struct Reader<'a> {
    pub files: &'a [&'a SourceFile],
    pub bindings: &'a Bindings,
}

/// An expression read from one file, and where it ended.
pub(crate) type Read = Result<(Expr, usize), String>;

impl Reader<'_> {
    /// The expression at token `i` of file `file`.
    pub fn expr(&self, file: usize, i: usize) -> Read {
        Parser {
            r: self,
            src: self.files[file],
            depth: 0,
        }
        .sum(i)
    }

    /// Where `name`'s one declaration writes its value (file, first token), if it has one.
    pub fn declaration(&self, name: &str) -> Option<(usize, usize)> {
        self.bindings.sole_declaration(name)
    }
}

struct Parser<'a> {
    r: &'a Reader<'a>,
    src: &'a SourceFile,
    depth: usize,
}

impl Parser<'_> {
    fn at(&self, i: usize) -> String {
        self.src.place(i)
    }

    fn punct(&self, i: usize, p: &str) -> bool {
        self.src.is_punct(i, p)
    }

    fn sum(&self, i: usize) -> Read {
        let (mut e, mut i) = self.product(i)?;
        while self.punct(i, "+") || self.punct(i, "-") {
            let op = self.src.toks[i].text.as_bytes()[0];
            let (b, j) = self.product(i + 1)?;
            e = Expr::Op(op, Box::new(e), Box::new(b));
            i = j;
        }
        Ok((e, i))
    }

    fn product(&self, i: usize) -> Read {
        let (mut e, mut i) = self.unary(i)?;
        while self.punct(i, "*") || self.punct(i, "/") {
            let op = self.src.toks[i].text.as_bytes()[0];
            let (b, j) = self.unary(i + 1)?;
            e = Expr::Op(op, Box::new(e), Box::new(b));
            i = j;
        }
        Ok((e, i))
    }

    fn unary(&self, i: usize) -> Read {
        if self.punct(i, "-") {
            let (e, j) = self.unary(i + 1)?;
            return Ok((Expr::Neg(Box::new(e)), j));
        }
        if self.punct(i, "+") {
            return self.unary(i + 1);
        }
        let (mut e, mut i) = self.primary(i)?;
        while self.punct(i, ".") {
            let k = match self.src.toks.get(i + 1).map(|t| t.text.as_str()) {
                Some("x") => 0,
                Some("y") => 1,
                Some("z") => 2,
                _ => {
                    return Err(format!(
                        "a component other than .x, .y, .z at {}",
                        self.at(i)
                    ));
                }
            };
            e = Expr::Component(Box::new(e), k);
            i += 2;
        }
        Ok((e, i))
    }

    fn primary(&self, i: usize) -> Read {
        let src = self.src;
        let Some(t) = src.toks.get(i) else {
            return Err(format!("a value missing at the end of {}", src.shown));
        };
        match (t.kind, t.text.as_str()) {
            (Tk::Number, n) => {
                let v: f64 = n
                    .parse()
                    .map_err(|_| format!("the number {n} at {}", self.at(i)))?;
                Ok((Expr::Num(finite(v)?), i + 1))
            }
            (Tk::Punct, "(") => {
                let (e, j) = self.sum(i + 1)?;
                if !self.punct(j, ")") {
                    return Err(format!("an expression it cannot read at {}", self.at(j)));
                }
                Ok((e, j + 1))
            }
            (Tk::Punct, "<") => {
                let mut parts = Vec::new();
                let mut j = i + 1;
                loop {
                    let (e, k) = self.sum(j)?;
                    parts.push(e);
                    if self.punct(k, ",") && parts.len() < 3 {
                        j = k + 1;
                    } else if self.punct(k, ">") && parts.len() == 3 {
                        let [a, b, c]: [Expr; 3] = parts.try_into().expect("three parts");
                        return Ok((Expr::Vector(Box::new([a, b, c])), k + 1));
                    } else {
                        return Err(format!("a vector other than <x, y, z> at {}", self.at(i)));
                    }
                }
            }
            (Tk::Word, "x") => Ok((unit(0), i + 1)),
            (Tk::Word, "y") => Ok((unit(1), i + 1)),
            (Tk::Word, "z") => Ok((unit(2), i + 1)),
            (Tk::Word, "pi") => Ok((Expr::Num(std::f64::consts::PI), i + 1)),
            (Tk::Word, "image_width") => Ok((Expr::ImageWidth, i + 1)),
            (Tk::Word, "image_height") => Ok((Expr::ImageHeight, i + 1)),
            (Tk::Word, name) if self.punct(i + 1, "(") => self.call(name, i),
            (Tk::Word, name) => Ok((self.identifier(name, i)?, i + 1)),
            _ => Err(format!("`{}` at {}", t.text, self.at(i))),
        }
    }

    fn call(&self, name: &str, i: usize) -> Read {
        let Some((func, arity)) = Func::named(name) else {
            return Err(format!("the call of {name} at {}", self.at(i)));
        };
        let mut args = Vec::new();
        let mut j = i + 2;
        loop {
            let (e, k) = self.sum(j)?;
            args.push(e);
            if self.punct(k, ",") && args.len() < arity {
                j = k + 1;
            } else if self.punct(k, ")") && args.len() == arity {
                return Ok((Expr::Call(func, args), k + 1));
            } else {
                return Err(format!("the call of {name} at {}", self.at(i)));
            }
        }
    }

    /// The value of identifier `name`, read from its one top-level declaration.
    fn identifier(&self, name: &str, i: usize) -> Result<Expr, String> {
        let unknown = || {
            format!(
                "{name} at {} (not bound exactly once at top level to a constant)",
                self.at(i)
            )
        };
        if self.depth >= MAX_DEPTH {
            return Err(unknown());
        }
        let (file, at) = self.r.declaration(name).ok_or_else(unknown)?;
        let inner = Parser {
            r: self.r,
            src: self.r.files[file],
            depth: self.depth + 1,
        };
        let (e, end) = inner.sum(at).map_err(|e| format!("{} ({e})", unknown()))?;
        if !inner.punct(end, ";") {
            return Err(unknown());
        }
        Ok(e)
    }
}

fn unit(k: usize) -> Expr {
    let mut c = [Expr::Num(0.0), Expr::Num(0.0), Expr::Num(0.0)];
    c[k] = Expr::Num(1.0);
    Expr::Vector(Box::new(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(decls: &str, expr: &str) -> Result<Value, String> {
        let src = SourceFile::new(
            "x.pov".into(),
            "x.pov".into(),
            format!("{decls}\n#declare Pipov_E = {expr};").as_bytes(),
        );
        let b = Bindings::new(&[&src], &["Given".into()]);
        let files = [&src];
        let r = Reader {
            files: &files,
            bindings: &b,
        };
        let (file, at) = r.declaration("Pipov_E").unwrap();
        let (e, end) = r.expr(file, at)?;
        assert!(src.is_punct(end, ";"), "{expr}: stopped early");
        e.eval(640.0, 480.0)
    }

    #[test]
    fn literals_arithmetic_and_identifiers() {
        let v = |x: f64, y: f64, z: f64| Ok(Value::Vector([x, y, z]));
        assert_eq!(eval("", "<0, 2, -5>"), v(0.0, 2.0, -5.0));
        assert_eq!(eval("", "x*1.5"), v(1.5, 0.0, 0.0));
        assert_eq!(eval("", "4/3"), Ok(Value::Float(4.0 / 3.0)));
        assert_eq!(eval("", "-2*3 + 1"), Ok(Value::Float(-5.0)));
        assert_eq!(
            eval("", "image_width/image_height"),
            Ok(Value::Float(4.0 / 3.0))
        );
        assert_eq!(eval("", "y + 1"), v(1.0, 2.0, 1.0));
        assert_eq!(eval("", "<1, 2, 3>.y"), Ok(Value::Float(2.0)));
        assert_eq!(eval("", "vlength(<3, 4, 0>)"), Ok(Value::Float(5.0)));
        assert_eq!(
            eval("#declare A = 2;\n#declare B = <A, 0, A*2>;", "B - x"),
            v(1.0, 0.0, 4.0)
        );
    }

    #[test]
    fn what_it_cannot_read_is_an_error_naming_it() {
        for (decls, e, says) in [
            ("", "clock", "clock"),
            ("", "Given", "Given"),
            ("#declare A = 1; #declare A = 2;", "A", "A"),
            ("#if (1) #declare A = 1; #end", "A", "A"),
            ("#declare A = rand(S);", "A", "rand"),
            ("", "<1, 2>", "vector"),
            ("", "1 / 0", "division"),
            ("", "f(1)", "f"),
            ("#declare A = B; #declare B = A;", "A", "A"),
        ] {
            let got = eval(decls, e);
            assert!(
                got.as_ref().is_err_and(|m| m.contains(says)),
                "{decls} {e}: {got:?}"
            );
        }
    }
}
