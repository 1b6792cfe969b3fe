//! Numbers of attributes: exactly as many finite values as the attribute needs, or an error
//! naming the joint, element, attribute and token.

use super::error::{KindResult, UrdfErrorKind};
use super::scan::Element;

/// Where a number comes from, for error messages.
pub(super) struct Site<'a> {
    pub(super) joint: &'a str,
    pub(super) element: &'static str,
    pub(super) attribute: &'static str,
    pub(super) line: usize,
}

impl Site<'_> {
    pub(super) fn bad(&self, value: &str, problem: String) -> UrdfErrorKind {
        UrdfErrorKind::BadNumber {
            line: self.line,
            joint: self.joint.to_owned(),
            element: self.element,
            attribute: self.attribute,
            value: value.to_owned(),
            problem,
        }
    }
}

/// Exactly `K` whitespace-separated finite numbers.
pub(super) fn parse_numbers<const K: usize>(site: &Site<'_>, value: &str) -> KindResult<[f64; K]> {
    let mut out = [0.0; K];
    let mut count = 0;
    for token in value.split_whitespace() {
        let x: f64 = token
            .parse()
            .map_err(|_| site.bad(value, format!("\"{token}\" is not a number")))?;
        if !x.is_finite() {
            return Err(site.bad(value, format!("\"{token}\" is not finite")));
        }
        if count < K {
            out[count] = x;
        }
        count += 1;
    }
    if count != K {
        let unit = if K == 1 { "number" } else { "numbers" };
        return Err(site.bad(value, format!("expected {K} {unit}, found {count}")));
    }
    Ok(out)
}

pub(super) fn optional_numbers<const K: usize>(
    element: Option<&Element>,
    joint: &str,
    element_name: &'static str,
    attribute: &'static str,
) -> KindResult<Option<[f64; K]>> {
    let Some(e) = element else { return Ok(None) };
    let Some(value) = e.get(attribute) else {
        return Ok(None);
    };
    let site = Site {
        joint,
        element: element_name,
        attribute,
        line: e.line,
    };
    parse_numbers::<K>(&site, value).map(Some)
}
