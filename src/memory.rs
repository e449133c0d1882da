//! Handing freed memory back to the system between the phases of a long run.

/// glibc keeps freed memory in each thread's arena, and over many chunks of a streamed sweep
/// (or the row groups of a merge) the arenas fragment: without this, 10⁶ rods peaked 10 MB
/// above 10⁵ (`MALLOC_ARENA_MAX=1` showed the cause, at 13 % of the speed).
pub fn release_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only releases memory the allocator holds free.
    unsafe {
        libc::malloc_trim(0);
    }
}
