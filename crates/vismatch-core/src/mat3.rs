//! 3×3 matrices for colour conversions, row-major: `out[i] = Σ_j m[i][j] · in[j]`.

/// A 3×3 matrix, rows applied to column vectors.
pub type Mat3 = [[f64; 3]; 3];

/// The identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `a · b`.
#[must_use]
pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// `m · v`.
#[must_use]
pub fn apply(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    m.map(|r| r[0] * v[0] + r[1] * v[1] + r[2] * v[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_and_application_agree() {
        let a: Mat3 = [[1.0, 2.0, 0.0], [0.0, 1.0, 3.0], [4.0, 0.0, 1.0]];
        let b: Mat3 = [[0.5, 0.0, 1.0], [1.0, 1.0, 0.0], [0.0, 2.0, 1.0]];
        let v = [1.0, -2.0, 0.5];
        let left = apply(&mul(&a, &b), v);
        let right = apply(&a, apply(&b, v));
        assert_eq!(left, right, "(ab)v = a(bv) on small integers and halves");
        assert_eq!(mul(&a, &IDENTITY), a, "identity on the right");
    }
}
