// test_threads.cpp - the encoder on several threads: the container must be
// the same, byte for byte, whatever the thread count (EncodeOptions::
// threads), on generated meshes and on a shared one; and the helpers that
// hand out the work (parallel_for, TaskPool) must run every item once and
// report failures as one thread would.
#include <atomic>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "../lib/encoder/parallel.hpp"
#include "srmesh_encoder.hpp"

// cmocka last: its macros would clash with the C++ headers.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

namespace {

std::vector<uint8_t> encode_with(const srm::Mesh &mesh, int threads, srm::EncodeReport *report = nullptr) {
    srm::EncodeOptions o;
    o.threads = threads;
    return srm::encode(mesh, o, report);
}

// The same bytes at 1 thread and at each of `counts` (0: every core).
void same_for_counts(const srm::Mesh &mesh, const char *name, const std::vector<int> &counts,
                     srm::EncodeReport *report) {
    const std::vector<uint8_t> one = encode_with(mesh, 1, report);
    assert_true(one.size() > 100);
    for (int threads : counts) {
        const std::vector<uint8_t> other = encode_with(mesh, threads);
        if (other != one) {
            size_t at = 0;
            while (at < one.size() && at < other.size() && one[at] == other[at]) ++at;
            fail_msg("%s: %d threads give %zu bytes, 1 thread %zu; first difference at byte %zu", name, threads,
                     other.size(), one.size(), at);
        }
    }
}

void test_generated_mesh(void **) {
    srm::EncodeReport r;
#if defined(__SANITIZE_ADDRESS__)  // ten times slower there: one count besides 1 (the release run tries three)
    same_for_counts(srm::make_bumpy_sphere(4, 0.15f), "bumpy sphere", {3}, &r);
#else
    same_for_counts(srm::make_bumpy_sphere(4, 0.15f), "bumpy sphere", {2, 3, 0}, &r);
#endif
    // Both forms of the wavelets and several segments were coded.
    assert_true(r.segments > 1);
    assert_true(r.levels >= 2);
}

// A box has creases: with threads the files with and without them are
// coded at once, and the one kept must be the one a single thread keeps.
void test_creases_coded_at_once(void **) {
    srm::EncodeReport r;
    same_for_counts(srm::make_box(12, 0.15f), "box", {2}, &r);
    srm::EncodeOptions o;
    o.threads = 2;
    o.creases = srm::EncodeOptions::Creases::keep;
    srm::EncodeReport k;
    srm::encode(srm::make_box(12, 0.15f), o, &k);
    assert_true(k.crease_edges > 0);  // the path of two encodes at once was taken
}

void test_shared_mesh(void **) {
#if defined(__SANITIZE_ADDRESS__)  // ten times slower there: the generated meshes take the same paths
    skip();
#endif
    const char *path = "../shared/meshes/spot.obj";
    if (std::FILE *f = std::fopen(path, "rb")) {
        std::fclose(f);
    } else {
        std::printf("skipped: %s is not here\n", path);
        skip();
    }
    const srm::Mesh mesh = srm::load_mesh(path);
    const std::vector<uint8_t> one = encode_with(mesh, 1), two = encode_with(mesh, 2);
    assert_true(one == two);
}

void test_threads_option_range(void **) {
    srm::EncodeOptions o;
    assert_int_equal(o.threads, 0);
    for (int ok : {0, 1, 2, 64, 1024}) {
        o.threads = ok;
        srm::check_options(o);
    }
    for (int bad : {-1, 1025}) {
        o.threads = bad;
        bool refused = false;
        try {
            srm::check_options(o);
        } catch (const srm::Error &e) {
            refused = e.code == srm::ErrorCode::bad_option && std::string(e.what()).find("threads") != std::string::npos;
        }
        assert_true(refused);
    }
}

void test_parallel_for(void **) {
    for (int threads : {1, 2, 3, 8}) {
        std::vector<std::atomic<int>> runs(1000);
        srm::parallel_for(threads, runs.size(), [&](size_t i) { ++runs[i]; });
        for (const auto &r : runs) assert_int_equal(r.load(), 1);
        // The lowest failing item's exception.
        std::atomic<int> ran{0};
        std::string what;
        try {
            srm::parallel_for(threads, 100, [&](size_t i) {
                ++ran;
                if (i == 37 || i == 80) throw std::runtime_error("item " + std::to_string(i));
            });
        } catch (const std::runtime_error &e) {
            what = e.what();
        }
        assert_string_equal(what.c_str(), "item 37");
        if (threads == 1) assert_int_equal(ran.load(), 38);   // one thread stops there
        else assert_int_equal(ran.load(), 100);
    }
    assert_true(srm::resolve_threads(0) >= 1);
    assert_int_equal(srm::resolve_threads(3), 3);
}

// The kept pool over many small batches, as the simplifier uses it: every
// item of every batch once, whatever the batch size, and the lowest failing
// item's exception.
void test_task_pool(void **) {
    for (int threads : {1, 2, 3}) {
        srm::TaskPool pool(threads);
        std::vector<std::atomic<int>> runs(5000);
        size_t total = 0;
        for (size_t batch = 0; batch < 3000; ++batch) {
            const size_t count = batch % 9 == 8 ? 500 : batch % 9;
            for (size_t i = 0; i < count; ++i) runs[i] = 0;
            pool.run(count, [&](size_t i) { ++runs[i]; });
            for (size_t i = 0; i < count; ++i) assert_int_equal(runs[i].load(), 1);
            total += count;
        }
        assert_true(total > 100000);
        std::atomic<int> ran{0};
        std::string what;
        try {
            pool.run(100, [&](size_t i) {
                ++ran;
                if (i == 37 || i == 80) throw std::runtime_error("item " + std::to_string(i));
            });
        } catch (const std::runtime_error &e) {
            what = e.what();
        }
        assert_string_equal(what.c_str(), "item 37");
        if (threads == 1) assert_int_equal(ran.load(), 38);
        else assert_int_equal(ran.load(), 100);
        // Still serves after a failure.
        std::atomic<int> after{0};
        pool.run(64, [&](size_t) { ++after; });
        assert_int_equal(after.load(), 64);
    }
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_parallel_for),
        cmocka_unit_test(test_task_pool),
        cmocka_unit_test(test_threads_option_range),
        cmocka_unit_test(test_generated_mesh),
        cmocka_unit_test(test_creases_coded_at_once),
        cmocka_unit_test(test_shared_mesh),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
