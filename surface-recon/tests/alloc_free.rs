//! The per-step calls allocate nothing once their workspace has seen a cloud of the same size:
//! a counting global allocator around the second call of `reconstruct_into` (sequential, and
//! the slab mode on a 2-thread pool) and of `fill_holes_into`.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::{CavityPlate, fibonacci_spacing, fibonacci_sphere};
use surface_recon::nalgebra::Point3;
use surface_recon::{BallPivotParams, BallPivotWorkspace, HoleFillParams, HoleFillWorkspace, fill_holes_into, reconstruct_into};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn second_reconstruction_allocates_nothing() {
    let plate = CavityPlate { n: [40, 32, 30], dx: 1.0, radius: 6.0, depth: 22.0, open: true };
    let (pp, pn) = plate.surface();
    let (sp, sn) = fibonacci_sphere(3000, 1.0, Point3::origin());
    let plate_params = BallPivotParams::from_spacing(1.0);
    let sphere_params = BallPivotParams::from_spacing(fibonacci_spacing(3000, 1.0));
    let mut ws = BallPivotWorkspace::new();
    // Warm up on both clouds (capacities grow to the larger of the two).
    reconstruct_into(&pp, &pn, &plate_params, &mut ws).unwrap();
    reconstruct_into(&sp, &sn, &sphere_params, &mut ws).unwrap();
    for (name, p, n, params) in [("plate", &pp, &pn, &plate_params), ("sphere", &sp, &sn, &sphere_params)] {
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        let stats = reconstruct_into(p, n, params, &mut ws).unwrap();
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(stats.triangles > 1000);
        assert_eq!(after - before, 0, "{name}: {} allocations in a warm reconstruct_into", after - before);
    }
    // Hole filling on the plate mesh with every 50th triangle removed: a warm workspace and an
    // output vector with room for the fills allocate nothing.
    reconstruct_into(&pp, &pn, &plate_params, &mut ws).unwrap();
    let holed: Vec<[u32; 3]> = ws.triangles().iter().enumerate().filter(|(t, _)| t % 50 != 7).map(|(_, t)| *t).collect();
    let mut hws = HoleFillWorkspace::default();
    let hp = HoleFillParams::default();
    let mut tris = Vec::with_capacity(holed.len() + 1000);
    tris.extend_from_slice(&holed);
    let warm = fill_holes_into(&pp, &mut tris, &hp, &mut hws);
    tris.clear();
    tris.extend_from_slice(&holed);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let stats = fill_holes_into(&pp, &mut tris, &hp, &mut hws);
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(stats.filled > 10 && stats == warm, "{stats:?}");
    assert_eq!(after - before, 0, "hole filling: {} allocations in a warm fill_holes_into", after - before);
    // Slab mode on a 2-thread pool (in the same test: the counter is global).
    let wide = CavityPlate { n: [64, 32, 30], dx: 1.0, radius: 6.0, depth: 22.0, open: true };
    let (wp, wn) = wide.surface();
    let params = BallPivotParams { slabs: 2, ..BallPivotParams::from_spacing(1.0) };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("pool");
    let mut ws = BallPivotWorkspace::new();
    pool.install(|| reconstruct_into(&wp, &wn, &params, &mut ws)).unwrap();
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let stats = pool.install(|| reconstruct_into(&wp, &wn, &params, &mut ws)).unwrap();
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    assert!(stats.triangles > 1000 && stats.seeds >= 2, "{stats:?}");
    assert_eq!(after - before, 0, "slab mode: {} allocations in a warm reconstruct_into", after - before);
}
