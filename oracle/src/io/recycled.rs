//! Blocks handed on — a mission's records from the reader to the run (on the run's thread), a
//! run's rows from the filter to the writer (on a thread of its own) — and given back once
//! used, so that a long run goes on filling the same few blocks: a fresh block is fresh
//! memory, which the kernel zeroes on first touch (docs/performance.md: as costly as parsing, on
//! the machine measured).

use std::sync::mpsc::{Receiver, SyncSender};

/// A block of `T` that goes back, emptied, to its [`Recycler`] when dropped.
pub struct Recycled<T> {
    items: Vec<T>,
    home: Option<SyncSender<Vec<T>>>,
}

impl<T> Recycled<T> {
    /// A block that goes nowhere when dropped.
    pub fn alone(items: Vec<T>) -> Self {
        Recycled { items, home: None }
    }
}

impl<T> std::ops::Deref for Recycled<T> {
    type Target = [T];

    fn deref(&self) -> &[T] {
        &self.items
    }
}

impl<T> AsRef<[T]> for Recycled<T> {
    fn as_ref(&self) -> &[T] {
        &self.items
    }
}

impl<T> Drop for Recycled<T> {
    fn drop(&mut self) {
        if let Some(home) = self.home.take() {
            let mut items = std::mem::take(&mut self.items);
            items.clear();
            // A full or closed home: the block is freed instead.
            let _ = home.try_send(items);
        }
    }
}

/// Where the blocks of one producer come back: it fills a returned one before it makes another.
pub struct Recycler<T> {
    home: SyncSender<Vec<T>>,
    returned: Receiver<Vec<T>>,
    capacity: usize,
}

impl<T> Recycler<T> {
    /// New blocks get room for `capacity` items; at most `kept` returned blocks wait for reuse.
    pub fn new(capacity: usize, kept: usize) -> Self {
        let (home, returned) = std::sync::mpsc::sync_channel(kept);
        Recycler { home, returned, capacity }
    }

    /// An empty block to fill: a returned one if any.
    pub fn empty(&self) -> Vec<T> {
        self.returned.try_recv().unwrap_or_else(|_| Vec::with_capacity(self.capacity))
    }

    /// `items` as a block that comes back here when dropped.
    pub fn send(&self, items: Vec<T>) -> Recycled<T> {
        Recycled { items, home: Some(self.home.clone()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dropped block comes back empty with its room, and is the next one filled; beyond
    /// what the recycler keeps, or alone, a block is simply freed.
    #[test]
    fn a_dropped_block_comes_back_empty_to_be_filled_again() {
        let recycler = Recycler::new(8, 1);
        let mut items = recycler.empty();
        assert_eq!(items.capacity(), 8);
        items.extend(0..20);
        let (pointer, room) = (items.as_ptr(), items.capacity());
        let (block, other) = (recycler.send(items), recycler.send(vec![4]));
        assert_eq!(&*block, &(0..20).collect::<Vec<_>>()[..]);
        assert_eq!(block.as_ref(), &*block);
        drop(block);
        drop(other);
        // The grown block itself, not a fresh one of 8.
        let again = recycler.empty();
        assert_eq!((again.len(), again.as_ptr(), again.capacity()), (0, pointer, room));
        assert_eq!(recycler.empty().capacity(), 8, "the second was not kept");
        drop(Recycled::alone(vec![5]));
        assert_eq!(recycler.empty().capacity(), 8);
    }
}
