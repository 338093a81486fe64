//! The photon kd-tree: a permutation of its input with the kd and left-balanced shape, the same
//! tree whatever the input order, and queries equal to brute force.

use fuji_kernel::photon::Photon;
use fuji_kernel::photon::kdtree::{Found, build, left_size, nearest, nearest_where, within};
use fuji_kernel::photon::{irradiance, normal};
use glam::Vec3;
use proptest::prelude::*;

fn photon(p: [f32; 3], power: f32) -> Photon {
    Photon {
        position: Vec3::from_array(p),
        power: Vec3::splat(power),
        incoming: Vec3::Y,
        ..Photon::ZERO
    }
}

/// Photons on a coarse lattice, so that equal coordinates and equal distances are common.
fn photons() -> impl Strategy<Value = Vec<Photon>> {
    prop::collection::vec((prop::array::uniform3(-8i32..8), 0u8..4), 0..300).prop_map(|v| {
        v.into_iter()
            .map(|(p, w)| photon(p.map(|c| c as f32 * 0.25), f32::from(w)))
            .collect()
    })
}

/// The six axis directions, the normals of [`oriented`] photons.
const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// Photons of [`photons`], each on a surface facing one of [`AXES`].
fn oriented() -> impl Strategy<Value = Vec<Photon>> {
    (photons(), prop::collection::vec(0usize..6, 300)).prop_map(|(v, normals)| {
        v.into_iter()
            .zip(normals)
            .map(|(p, n)| Photon {
                normal: normal::encode(AXES[n]),
                ..p
            })
            .collect()
    })
}

fn bits(p: &Photon) -> [u32; 9] {
    let a = |v: Vec3| v.to_array().map(f32::to_bits);
    let [x, y, z] = a(p.position);
    let [r, g, b] = a(p.power);
    let [i, j, k] = a(p.incoming);
    [x, y, z, r, g, b, i, j, k]
}

/// Checks the kd property and returns the depth of the subtree over `tree[lo..hi]`.
fn check(tree: &[Photon], lo: usize, hi: usize) -> usize {
    if hi <= lo {
        return 0;
    }
    let mid = lo + left_size(hi - lo);
    let axis = usize::from(tree[mid].axis);
    let split = tree[mid].position[axis];
    assert!(tree[lo..mid].iter().all(|p| p.position[axis] <= split));
    assert!(tree[mid + 1..hi].iter().all(|p| p.position[axis] >= split));
    1 + check(tree, lo, mid).max(check(tree, mid + 1, hi))
}

fn brute_nearest(tree: &[Photon], at: Vec3, max_dist2: f32, k: usize) -> Vec<Found> {
    let mut all: Vec<Found> = tree
        .iter()
        .enumerate()
        .map(|(i, p)| Found {
            index: i as u32,
            dist2: (p.position - at).length_squared(),
        })
        .filter(|f| f.dist2 < max_dist2)
        .collect();
    all.sort_by(|a, b| (a.dist2, a.index).partial_cmp(&(b.dist2, b.index)).unwrap());
    all.truncate(k);
    all
}

#[test]
fn left_size_is_that_of_a_complete_tree() {
    // Count the nodes a complete tree of n nodes puts left of its root, in heap order.
    for n in 0..600usize {
        let mut left = 0;
        let mut frontier = vec![1usize]; // heap index of the root's left child
        while let Some(i) = frontier.pop() {
            if i < n {
                left += 1;
                frontier.push(2 * i + 1);
                frontier.push(2 * i + 2);
            }
        }
        assert_eq!(left_size(n), left, "{n}");
    }
    assert!(left_size(usize::MAX) < usize::MAX);
}

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::Direct(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/kdtree.proptest-regressions")),
        )),
        ..ProptestConfig::default()
    })]
    #[test]
    fn build_is_a_balanced_kd_tree_and_a_permutation(v in photons()) {
        let mut tree = v.clone();
        build(&mut tree).unwrap();
        let mut a: Vec<_> = v.iter().map(bits).collect();
        let mut b: Vec<_> = tree.iter().map(bits).collect();
        a.sort_unstable();
        b.sort_unstable();
        prop_assert_eq!(a, b);
        let depth = check(&tree, 0, tree.len());
        let balanced = usize::BITS as usize - tree.len().leading_zeros() as usize;
        prop_assert_eq!(depth, balanced);
    }

    /// The tree is a function of the photons, not of their order.
    #[test]
    fn the_tree_does_not_depend_on_input_order(v in photons(), seed in any::<u64>()) {
        let mut shuffled = v.clone();
        let mut s = seed;
        for i in (1..shuffled.len()).rev() {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            shuffled.swap(i, (s >> 33) as usize % (i + 1));
        }
        let (mut a, mut b) = (v, shuffled);
        build(&mut a).unwrap();
        build(&mut b).unwrap();
        prop_assert_eq!(a.iter().map(bits).collect::<Vec<_>>(), b.iter().map(bits).collect::<Vec<_>>());
    }

    #[test]
    fn nearest_equals_brute_force(v in photons(), q in prop::array::uniform3(-9.0f32..9.0), r in 0.0f32..30.0) {
        let mut tree = v;
        build(&mut tree).unwrap();
        let at = Vec3::from_array(q);
        for k in [1usize, 4, 16] {
            let want = brute_nearest(&tree, at, r, k);
            let found = nearest::<16>(&tree, at, r, k);
            prop_assert_eq!(&found[..], &want[..], "k = {}", k);
        }
    }

    /// Among the photons a filter keeps (here: those on surfaces facing one way), the nearest
    /// are those brute force finds, as if the others were not in the tree.
    #[test]
    fn nearest_where_equals_brute_force_among_the_kept(v in oriented(), q in prop::array::uniform3(-9.0f32..9.0), r in 0.0f32..30.0, facing in 0usize..6) {
        let mut tree = v;
        build(&mut tree).unwrap();
        let at = Vec3::from_array(q);
        let keep = |p: &Photon| p.normal().dot(AXES[facing]) >= 0.9;
        for k in [1usize, 4, 16] {
            let want: Vec<Found> = brute_nearest(&tree, at, r, usize::MAX)
                .into_iter()
                .filter(|f| keep(&tree[f.index as usize]))
                .take(k)
                .collect();
            let found = nearest_where::<16>(&tree, at, r, k, keep);
            prop_assert_eq!(&found[..], &want[..], "k = {}", k);
        }
    }

    /// A precomputed-irradiance lookup answers with the nearest point whose normal agrees, the
    /// lower index on equal distances, and with nothing where none does within the radius.
    #[test]
    fn irradiance_lookup_is_the_nearest_agreeing_point(v in oriented(), q in prop::array::uniform3(-9.0f32..9.0), radius in 0.0f32..6.0, facing in 0usize..6) {
        let mut tree = v;
        build(&mut tree).unwrap();
        let at = Vec3::from_array(q);
        let n = AXES[facing];
        let want = brute_nearest(&tree, at, radius * radius, usize::MAX)
            .into_iter()
            .find(|f| tree[f.index as usize].normal().dot(n) >= irradiance::NORMAL_AGREEMENT)
            .map(|f| tree[f.index as usize].power);
        prop_assert_eq!(irradiance::lookup(&tree, at, n, radius), want);
    }

    #[test]
    fn within_finds_exactly_the_photons_in_the_ball(v in photons(), q in prop::array::uniform3(-9.0f32..9.0), r in 0.0f32..30.0) {
        let mut tree = v;
        build(&mut tree).unwrap();
        let at = Vec3::from_array(q);
        let mut got = Vec::new();
        within(&tree, at, r, |i, _| { got.push(i); r });
        got.sort_unstable();
        let want: Vec<u32> = brute_nearest(&tree, at, r, usize::MAX).iter().map(|f| f.index).collect::<std::collections::BTreeSet<_>>().into_iter().collect();
        prop_assert_eq!(got, want);
    }
}
