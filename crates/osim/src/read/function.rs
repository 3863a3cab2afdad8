//! Function elements (`Constant`, `LinearFunction`, `SimmSpline`, ...) to [`FunctionDoc`].

use super::xml::{Bound, Ctx, N, Res, child, elements, name_attr};
use crate::document::FunctionDoc;

/// Tags of the function types this reader represents (unsupported ones are listed separately).
const FUNCTION_TAGS: &[&str] = &[
    "Constant",
    "LinearFunction",
    "SimmSpline",
    "NaturalCubicSpline",
    "natCubicSpline",
    "PiecewiseLinearFunction",
    "PolynomialFunction",
    "MultiplierFunction",
];

/// Known OpenSim function types that are not supported (they would change the numbers).
const UNSUPPORTED_FUNCTION_TAGS: &[&str] = &[
    "GCVSpline",
    "Sine",
    "StepFunction",
    "PiecewiseConstantFunction",
    "FunctionAdapter",
    "LinearFunctionOfOneVariable",
    "MultivariatePolynomialFunction",
    "ExpressionBasedFunction",
    "XYFunctionInterface",
];

/// True if the tag names a function element (supported or not).
pub(crate) fn is_function_tag(tag: &str) -> bool {
    FUNCTION_TAGS.contains(&tag) || UNSUPPORTED_FUNCTION_TAGS.contains(&tag)
}

/// A function-valued property of `parent` called `prop` (or one of its aliases).
///
/// Accepts the 2.x/3.x form `<prop><LinearFunction>..</LinearFunction></prop>` and the 4.x form
/// `<LinearFunction name="prop">..</LinearFunction>`. `Ok(None)` if absent or empty
/// (`<prescribed_function />`).
pub(crate) fn function_prop<'a, 'i>(ctx: &Ctx<'a, 'i>, parent: N<'a, 'i>, props: &[&str]) -> Res<Option<FunctionDoc>> {
    for prop in props {
        if let Some(p) = child(parent, prop) {
            let mut kids = elements(p);
            return match kids.next() {
                None => Ok(None),
                Some(f) => Ok(Some(parse_function(ctx, f)?)),
            };
        }
    }
    for prop in props {
        if let Some(f) = elements(parent).find(|c| is_function_tag(c.tag_name().name()) && name_attr(*c) == *prop) {
            return Ok(Some(parse_function(ctx, f)?));
        }
    }
    Ok(None)
}

fn knots<'a, 'i>(ctx: &Ctx<'a, 'i>, f: N<'a, 'i>) -> Res<(Vec<f64>, Vec<f64>)> {
    let xn = child(f, "x").ok_or_else(|| ctx.missing(f, "x", "knot abscissae"))?;
    let yn = child(f, "y").ok_or_else(|| ctx.missing(f, "y", "knot values"))?;
    let x = ctx.numbers(xn)?;
    let y = ctx.numbers(yn)?;
    if x.len() != y.len() {
        return Err(ctx.bad(yn, format!("{} values (as many as x)", x.len()), format!("{}", y.len())));
    }
    if x.len() < 2 {
        return Err(ctx.bad(xn, "at least 2 knots", format!("{}", x.len())));
    }
    for (n, v) in [(xn, &x), (yn, &y)] {
        for &e in v.iter() {
            ctx.check(n, e, Bound::Finite, "")?;
        }
    }
    if x.windows(2).any(|w| w[1] < w[0]) {
        return Err(ctx.bad(xn, "knots in non-decreasing order", "a decreasing pair"));
    }
    Ok((x, y))
}

/// Parse one function element.
pub(crate) fn parse_function<'a, 'i>(ctx: &Ctx<'a, 'i>, f: N<'a, 'i>) -> Res<FunctionDoc> {
    let tag = f.tag_name().name();
    match tag {
        "Constant" => Ok(FunctionDoc::Constant(ctx.f64_or(f, &["value"], 0.0, Bound::Finite, "")?)),
        "LinearFunction" => match child(f, "coefficients") {
            None => Ok(FunctionDoc::Linear { slope: 1.0, intercept: 0.0 }),
            Some(c) => {
                let v = ctx.numbers_k(c, 2)?;
                let slope = ctx.check(c, v[0], Bound::Finite, "")?;
                let intercept = ctx.check(c, v[1], Bound::Finite, "")?;
                Ok(FunctionDoc::Linear { slope, intercept })
            }
        },
        "SimmSpline" | "NaturalCubicSpline" | "natCubicSpline" => {
            let (x, y) = knots(ctx, f)?;
            Ok(FunctionDoc::SimmSpline { x, y })
        }
        "PiecewiseLinearFunction" => {
            let (x, y) = knots(ctx, f)?;
            Ok(FunctionDoc::PiecewiseLinear { x, y })
        }
        "PolynomialFunction" => {
            let c =
                child(f, "coefficients").ok_or_else(|| ctx.missing(f, "coefficients", "polynomial coefficients"))?;
            let coefficients = ctx.numbers(c)?;
            if coefficients.is_empty() {
                return Err(ctx.bad(c, "at least one coefficient", "none"));
            }
            for &e in &coefficients {
                ctx.check(c, e, Bound::Finite, "")?;
            }
            Ok(FunctionDoc::Polynomial { coefficients })
        }
        "MultiplierFunction" => {
            let inner = function_prop(ctx, f, &["function"])?
                .ok_or_else(|| ctx.missing(f, "function", "the inner function of a MultiplierFunction"))?;
            let scale = ctx.f64_or(f, &["scale"], 1.0, Bound::Finite, "")?;
            Ok(FunctionDoc::Multiplier { function: Box::new(inner), scale })
        }
        other if UNSUPPORTED_FUNCTION_TAGS.contains(&other) => {
            Err(ctx.unsupported(f, format!("function type {other} (supported: {})", FUNCTION_TAGS.join(", "))))
        }
        other => Err(ctx.bad(f, format!("a function element ({})", FUNCTION_TAGS.join(", ")), format!("<{other}>"))),
    }
}
