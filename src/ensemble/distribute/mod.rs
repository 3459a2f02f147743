//! Distribution: a run split into shards that `merge` makes whole again, the same bytes as on
//! one machine ([`shard`]), and a run across MPI ranks (`mpi`, feature `mpi`).

#[cfg(feature = "mpi")]
pub mod mpi;
pub mod shard;
