use nalgebra::DMatrix;
use redarm::kinematics::svd::SvdScratch;
fn main() {
    let a = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, -1.0, 0.5, 2.0]);
    let mut s = SvdScratch::new(2, 3);
    s.decompose(&a);
    println!("cold sweeps {}", s.sweeps);
    let b = &a + DMatrix::from_row_slice(2, 3, &[1e-3, 0.0, -2e-3, 0.0, 1e-3, 0.0]);
    s.decompose_warm(&b);
    println!("warm sweeps {}", s.sweeps);
    let a = DMatrix::from_fn(6, 7, |i, j| ((i * 7 + j) as f64 * 0.37).sin());
    let mut s = SvdScratch::new(6, 7);
    s.decompose(&a);
    println!("6x7 cold sweeps {}", s.sweeps);
    let b = &a + DMatrix::from_fn(6, 7, |i, j| 1e-3 * ((i + j) as f64).cos());
    s.decompose_warm(&b);
    println!("6x7 warm sweeps {}", s.sweeps);
}
