//! Structure-of-arrays views of a chunk of rollouts.

/// A read-only chunk of `len` rollouts, one contiguous slice per component.
#[derive(Debug, Clone, Copy)]
pub struct Batch<'a> {
    data: &'a [f32],
    len: usize,
    /// The same rollouts' controls of the step before, when this batch is a step's controls.
    previous: Option<&'a [f32]>,
}

impl<'a> Batch<'a> {
    /// Views `data` as `data.len() / len` components of `len` rollouts each.
    ///
    /// # Panics
    /// If `len` is zero or does not divide `data.len()`.
    pub fn new(data: &'a [f32], len: usize) -> Self {
        assert!(
            len > 0 && data.len().is_multiple_of(len),
            "batch of {} values is not a whole number of {len}-rollout columns",
            data.len()
        );
        Self {
            data,
            len,
            previous: None,
        }
    }

    /// This batch of a step's controls with the same rollouts' controls of the step before
    /// (see [`Batch::previous`]).
    ///
    /// # Panics
    /// If `previous` has another shape.
    pub fn with_previous(self, previous: Batch<'a>) -> Self {
        assert!(
            previous.len == self.len && previous.data.len() == self.data.len(),
            "the previous controls' batch has another shape"
        );
        Self {
            previous: Some(previous.data),
            ..self
        }
    }

    /// In a rollout, the controls the step before this batch's (at the first step, the command
    /// applied last: see `Controller::set_applied_command`), so that a cost can price the change
    /// of the control; `None` for a batch built anywhere else.
    ///
    /// ```
    /// use mppi::Batch;
    /// let (now, before) = ([1.0, 3.0], [0.5, 3.0]);
    /// let control = Batch::new(&now, 2).with_previous(Batch::new(&before, 2));
    /// assert_eq!(control.previous().unwrap().column(0), &[0.5, 3.0]);
    /// assert!(Batch::new(&now, 2).previous().is_none());
    /// ```
    pub fn previous(&self) -> Option<Batch<'a>> {
        self.previous.map(|data| Batch::new(data, self.len))
    }

    /// Number of rollouts.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a batch holds at least one rollout.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.data.len() / self.len
    }

    /// Component `i` of every rollout.
    pub fn column(&self, i: usize) -> &'a [f32] {
        &self.data[i * self.len..(i + 1) * self.len]
    }

    /// The first `N` components as slices.
    ///
    /// # Panics
    /// If the batch has fewer than `N` components.
    pub fn columns<const N: usize>(&self) -> [&'a [f32]; N] {
        std::array::from_fn(|i| self.column(i))
    }

    /// Component `i` of rollout `k`.
    pub fn get(&self, i: usize, k: usize) -> f32 {
        self.data[i * self.len + k]
    }

    /// All values, component-major.
    pub fn as_slice(&self) -> &'a [f32] {
        self.data
    }
}

/// A mutable chunk of `len` rollouts, one contiguous slice per component.
#[derive(Debug)]
pub struct BatchMut<'a> {
    data: &'a mut [f32],
    len: usize,
}

impl<'a> BatchMut<'a> {
    /// Views `data` as `data.len() / len` components of `len` rollouts each.
    ///
    /// # Panics
    /// If `len` is zero or does not divide `data.len()`.
    pub fn new(data: &'a mut [f32], len: usize) -> Self {
        assert!(
            len > 0 && data.len().is_multiple_of(len),
            "batch of {} values is not a whole number of {len}-rollout columns",
            data.len()
        );
        Self { data, len }
    }

    /// Number of rollouts.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a batch holds at least one rollout.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of components.
    pub fn dim(&self) -> usize {
        self.data.len() / self.len
    }

    /// A read-only view.
    pub fn as_batch(&self) -> Batch<'_> {
        Batch {
            data: self.data,
            len: self.len,
            previous: None,
        }
    }

    /// Component `i` of every rollout.
    pub fn column_mut(&mut self, i: usize) -> &mut [f32] {
        &mut self.data[i * self.len..(i + 1) * self.len]
    }

    /// The first `N` components as disjoint mutable slices.
    ///
    /// # Panics
    /// If the batch has fewer than `N` components.
    pub fn columns_mut<const N: usize>(&mut self) -> [&mut [f32]; N] {
        let len = self.len;
        let mut rest: &mut [f32] = self.data;
        std::array::from_fn(|_| {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
            rest = tail;
            head
        })
    }

    /// All values, component-major.
    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_component_major() {
        let data = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let b = Batch::new(&data, 3);
        assert_eq!(b.dim(), 2);
        assert_eq!(b.column(1), &[4.0, 5.0, 6.0]);
        assert_eq!(b.get(0, 2), 3.0);
        let [x, y] = b.columns();
        assert_eq!((x[0], y[0]), (1.0, 4.0));
    }

    #[test]
    fn columns_mut_are_disjoint() {
        let mut data = [0.0; 6];
        let mut b = BatchMut::new(&mut data, 2);
        let [a, c, d] = b.columns_mut();
        a[0] = 1.0;
        c[1] = 2.0;
        d[0] = 3.0;
        assert_eq!(data, [1.0, 0.0, 0.0, 2.0, 3.0, 0.0]);
    }

    #[test]
    #[should_panic(expected = "whole number")]
    fn ragged_batch_panics() {
        Batch::new(&[1.0, 2.0, 3.0], 2);
    }
}
