//! Units of coefficients: parse `kN/mm^3`-style expressions, check their dimension
//! against the field's, and convert to SI.

/// A physical dimension as exponents of mass (kg), length (m) and time (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dim {
    pub mass: f64,
    pub length: f64,
    pub time: f64,
}

impl Dim {
    pub const NONE: Dim = Dim { mass: 0.0, length: 0.0, time: 0.0 };
    pub const MASS: Dim = Dim { mass: 1.0, length: 0.0, time: 0.0 };
    pub const LENGTH: Dim = Dim { mass: 0.0, length: 1.0, time: 0.0 };
    pub const TIME: Dim = Dim { mass: 0.0, length: 0.0, time: 1.0 };
    pub const FORCE: Dim = Dim { mass: 1.0, length: 1.0, time: -2.0 };
    pub const VELOCITY: Dim = Dim { mass: 0.0, length: 1.0, time: -1.0 };
    pub const ACCELERATION: Dim = Dim { mass: 0.0, length: 1.0, time: -2.0 };
    pub const FREQUENCY: Dim = Dim { mass: 0.0, length: 0.0, time: -1.0 };
    pub const PRESSURE: Dim = Dim { mass: 1.0, length: -1.0, time: -2.0 };

    pub fn times(self, o: Dim) -> Dim {
        Dim { mass: self.mass + o.mass, length: self.length + o.length, time: self.time + o.time }
    }
    pub fn pow(self, p: f64) -> Dim {
        Dim { mass: self.mass * p, length: self.length * p, time: self.time * p }
    }
    pub fn per(self, o: Dim) -> Dim {
        self.times(o.pow(-1.0))
    }
    fn close(self, o: Dim) -> bool {
        (self.mass - o.mass).abs() < 1e-9 && (self.length - o.length).abs() < 1e-9 && (self.time - o.time).abs() < 1e-9
    }
    /// The SI spelling, e.g. `N/m^3`.
    pub fn si_name(self) -> String {
        for (d, name) in
            [(Dim::MASS, "kg"), (Dim::FREQUENCY, "1/s"), (Dim::VELOCITY, "m/s"), (Dim::ACCELERATION, "m/s^2")]
        {
            if self.close(d) {
                return name.to_string();
            }
        }
        // Express as N^a m^b s^c with a = mass exponent.
        let a = self.mass;
        let b = self.length - a;
        let c = self.time + 2.0 * a;
        let mut num = vec![];
        let mut den = vec![];
        for (sym, e) in [("N", a), ("m", b), ("s", c)] {
            if e.abs() < 1e-9 {
                continue;
            }
            let p = e.abs();
            let s = if (p - 1.0).abs() < 1e-9 { sym.to_string() } else { format!("{sym}^{}", fmt_exp(p)) };
            if e > 0.0 {
                num.push(s)
            } else {
                den.push(s)
            }
        }
        let n = if num.is_empty() { "1".to_string() } else { num.join(" ") };
        if den.is_empty() {
            if num.is_empty() {
                "1 (dimensionless)".into()
            } else {
                n
            }
        } else {
            format!("{n}/{}", den.join("/"))
        }
    }
}

fn fmt_exp(p: f64) -> String {
    if (p - p.round()).abs() < 1e-9 {
        format!("{}", p.round() as i64)
    } else {
        format!("{p}")
    }
}

/// Factor to SI (`mantissa * 10^exp10`, so decimal prefixes convert exactly) and
/// dimension of one unit symbol.
fn symbol(s: &str) -> Option<(f64, i32, Dim)> {
    let (f, e, d) = match s {
        "kg" => (1.0, 0, Dim::MASS),
        "g" => (1.0, -3, Dim::MASS),
        "t" => (1.0, 3, Dim::MASS),
        "m" => (1.0, 0, Dim::LENGTH),
        "cm" => (1.0, -2, Dim::LENGTH),
        "mm" => (1.0, -3, Dim::LENGTH),
        "um" => (1.0, -6, Dim::LENGTH),
        "km" => (1.0, 3, Dim::LENGTH),
        "s" => (1.0, 0, Dim::TIME),
        "ms" => (1.0, -3, Dim::TIME),
        "min" => (60.0, 0, Dim::TIME),
        "Hz" => (1.0, 0, Dim::FREQUENCY),
        "N" => (1.0, 0, Dim::FORCE),
        "kN" => (1.0, 3, Dim::FORCE),
        "MN" => (1.0, 6, Dim::FORCE),
        "mN" => (1.0, -3, Dim::FORCE),
        "kgf" => (9.80665, 0, Dim::FORCE),
        "Pa" => (1.0, 0, Dim::PRESSURE),
        "kPa" => (1.0, 3, Dim::PRESSURE),
        "MPa" => (1.0, 6, Dim::PRESSURE),
        "g0" => (9.80665, 0, Dim::ACCELERATION),
        "rad" | "1" => (1.0, 0, Dim::NONE),
        _ => return None,
    };
    Some((f, e, d))
}

/// Parses a unit expression: symbols joined by `*`, `.`, space or `/`, each with an
/// optional `^p` (p may be negative or fractional): `kN/mm^3`, `N s/m`, `N*s^0.5/m^0.5`.
/// Returns the factor that converts a value in this unit to SI, and its dimension.
pub fn parse_unit(expr: &str) -> Result<(f64, Dim), String> {
    let e = expr.trim();
    if e.is_empty() {
        return Err("empty unit".into());
    }
    let mut factor = 1.0;
    let mut exp10 = 0.0;
    let mut dim = Dim::NONE;
    let mut sign = 1.0;
    let mut token = String::new();
    let flush = |token: &mut String,
                 sign: f64,
                 factor: &mut f64,
                 exp10: &mut f64,
                 dim: &mut Dim|
     -> Result<(), String> {
        if token.is_empty() {
            return Ok(());
        }
        let (sym, pow) = match token.split_once('^') {
            Some((s, p)) => {
                let p: f64 = p
                    .trim_matches(|c| c == '(' || c == ')')
                    .parse()
                    .map_err(|_| format!("bad exponent `{p}` in unit `{token}`"))?;
                (s, p)
            }
            None => (token.as_str(), 1.0),
        };
        let (f, e, d) = symbol(sym).ok_or_else(|| {
                format!("unknown unit symbol `{sym}` (known: kg g t m cm mm um km s ms min Hz N kN MN mN kgf Pa kPa MPa g0 rad)")
            })?;
        *factor *= f.powf(sign * pow);
        *exp10 += e as f64 * sign * pow;
        *dim = dim.times(d.pow(sign * pow));
        token.clear();
        Ok(())
    };
    for ch in e.chars() {
        match ch {
            '*' | '.' | ' ' | '·' => flush(&mut token, sign, &mut factor, &mut exp10, &mut dim)?,
            '/' => {
                flush(&mut token, sign, &mut factor, &mut exp10, &mut dim)?;
                sign = -1.0;
            }
            c => token.push(c),
        }
    }
    flush(&mut token, sign, &mut factor, &mut exp10, &mut dim)?;
    let p10 = if exp10.fract() == 0.0 { 10f64.powi(exp10 as i32) } else { 10f64.powf(exp10) };
    Ok((factor * p10, dim))
}

/// Converts `value` given in `unit` to SI, checking that the unit has dimension `want`.
pub fn to_si(value: f64, unit: &str, want: Dim) -> Result<f64, String> {
    Ok(value * unit_factor(unit, want)?)
}

/// The factor from `unit` to SI, checking that the unit has dimension `want`.
pub fn unit_factor(unit: &str, want: Dim) -> Result<f64, String> {
    let (f, d) = parse_unit(unit)?;
    if !d.close(want) {
        return Err(format!("unit `{unit}` has dimension {} but this field needs {}", d.si_name(), want.si_name()));
    }
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: hand conversions (1 kN/mm^3 = 1e12 N/m^3; 1 kN/mm = 1e6 N/m).
    #[test]
    fn converts_and_checks_dimensions() {
        let k3 = Dim::FORCE.per(Dim::LENGTH.pow(3.0));
        assert_eq!(to_si(0.25, "kN/mm^3", k3).unwrap(), 0.25e12);
        assert!((to_si(0.21, "kN/mm", Dim::FORCE.per(Dim::LENGTH)).unwrap() - 2.1e5).abs() < 1e-6);
        assert!((to_si(2.0, "N s/m", Dim::FORCE.per(Dim::VELOCITY)).unwrap() - 2.0).abs() < 1e-15);
        assert!(to_si(1.0, "kN/mm^2", k3).unwrap_err().contains("needs N/m^3"));
        assert!(to_si(1.0, "kN/nm", k3).unwrap_err().contains("unknown unit symbol `nm`"));
    }
}
