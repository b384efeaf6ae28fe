// checks.hpp - checks that fail a cmocka test only after the C++ objects
// are gone.
//
// cmocka's failures longjmp out of the test, past destructors. Checks record
// here instead, and run() fails the test once the body has returned.
// Include after cmocka.h.
#ifndef SRMESH_TESTS_CHECKS_HPP
#define SRMESH_TESTS_CHECKS_HPP

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <exception>

namespace {

int g_failed = 0;
char g_first[512];

void note(int line, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void note(int line, const char *fmt, ...) {
    char msg[400];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (g_failed == 0) std::snprintf(g_first, sizeof g_first, "line %d: %s", line, msg);
    if (g_failed < 10) std::printf("  FAILED line %d: %s\n", line, msg);
    ++g_failed;
}

#define EXPECT(cond) ((cond) ? (void)0 : note(__LINE__, "%s", #cond))
#define EXPECT_NEAR(a, b, tol)                                                                                   \
    do {                                                                                                         \
        const double a_ = (a), b_ = (b);                                                                         \
        if (!(std::abs(a_ - b_) <= (tol))) note(__LINE__, "%s = %.17g, expected %.17g within %g", #a, a_, b_, \
                                                double(tol));                                                    \
    } while (0)

template <class Body>
void run(Body body) {
    g_failed = 0;
    g_first[0] = 0;
    try {
        body();
    } catch (const std::exception &e) {
        note(__LINE__, "unexpected exception: %s", e.what());
    }
    if (g_failed) fail_msg("%d check(s) failed; the first at %s", g_failed, g_first);
}

}  // namespace

#endif
