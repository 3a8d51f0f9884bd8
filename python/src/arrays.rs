//! numpy in and out: inputs of shape `(width,)` (one) or `(n, width)` (a batch), read in
//! place where they are contiguous float64 (copied otherwise); outputs written straight
//! into new arrays. Batches of at least [`PARALLEL_FROM`] rows run on the rayon pool
//! with the GIL released.

use std::borrow::Cow;

use numpy::ndarray::IxDyn;
use numpy::{AllowTypeChange, PyArrayDyn, PyArrayLikeDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

/// Rows from which a batch runs in parallel (below it, the pool's start costs more than
/// it saves).
pub const PARALLEL_FROM: usize = 64;

/// An input of rows of `width` values: one row (`batch` None) or `batch` rows, borrowed
/// from the array where it is contiguous.
pub struct Rows<'a> {
    pub data: Cow<'a, [f64]>,
    pub batch: Option<usize>,
    pub width: usize,
}

impl Rows<'_> {
    /// Row `k`.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }
}

/// Read `a` as `(width,)` or `(n, width)`, every value finite.
pub fn rows<'a>(
    a: &'a PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    width: usize,
    what: &str,
) -> PyResult<Rows<'a>> {
    let shape = a.shape().to_vec();
    let batch = match shape.as_slice() {
        [w] if *w == width => None,
        [n, w] if *w == width => Some(*n),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{what}: expected an array of shape ({width},) or (n, {width}), found {}",
                shape_text(&shape)
            )));
        }
    };
    let data = match a.as_slice() {
        Ok(s) => Cow::Borrowed(s),
        Err(_) => Cow::Owned(a.as_array().iter().copied().collect()),
    };
    if let Some(k) = data.iter().position(|v| !v.is_finite()) {
        let at = match batch {
            None => format!("[{k}]"),
            Some(_) => format!("[{}, {}]", k / width, k % width),
        };
        return Err(PyValueError::new_err(format!(
            "{what}{at} is {}: expected finite values",
            data[k]
        )));
    }
    Ok(Rows { data, batch, width })
}

pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Compute `out_shape`-shaped results for rows `0..n` (one row when `batch` is None):
/// `f(scratch, k, out)` writes row `k`'s result, `out_shape`'s product of values. The
/// array has `out_shape` for one row and `(n, *out_shape)` for a batch.
pub fn map_rows<'py, S>(
    py: Python<'py>,
    batch: Option<usize>,
    out_shape: &[usize],
    scratch: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, &mut [f64]) + Sync + Send,
) -> PyResult<Bound<'py, PyAny>> {
    map_row_groups(py, batch, out_shape, 1, scratch, |s, k, _, out| {
        f(s, k, out)
    })
}

/// [`map_rows`] by groups of up to `group` rows: `f(scratch, first, rows, out)` writes the
/// results of rows `first..first + rows` into `out` (`rows` results of `out_shape`), so
/// that a kernel can take several rows at once.
pub fn map_row_groups<'py, S>(
    py: Python<'py>,
    batch: Option<usize>,
    out_shape: &[usize],
    group: usize,
    scratch: impl Fn() -> S + Sync + Send,
    f: impl Fn(&mut S, usize, usize, &mut [f64]) + Sync + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let out_width: usize = out_shape.iter().product();
    let n = batch.unwrap_or(1);
    let mut shape = Vec::with_capacity(out_shape.len() + 1);
    if let Some(b) = batch {
        shape.push(b);
    }
    shape.extend_from_slice(out_shape);
    // SAFETY: the array is new, C-contiguous, and every element is written below before
    // it is handed to Python.
    let array = unsafe { PyArrayDyn::<f64>::new(py, IxDyn(&shape), false) };
    if n * out_width > 0 {
        let out =
            unsafe { array.as_slice_mut() }.map_err(|e| PyValueError::new_err(e.to_string()))?;
        let each = |s: &mut S, (k, o): (usize, &mut [f64])| f(s, k * group, o.len() / out_width, o);
        if n < PARALLEL_FROM {
            let mut s = scratch();
            (out.chunks_mut(group * out_width).enumerate()).for_each(|x| each(&mut s, x));
        } else {
            py.detach(|| {
                out.par_chunks_mut(group * out_width)
                    .enumerate()
                    .for_each_init(&scratch, each)
            });
        }
    }
    Ok(array.into_any())
}
