// The pthread_once that the mesher links in place of glibc's (mesher/lazy_once.cpp): what
// std::call_once promises, under contention and when the initialisation throws.
#include <catch2/catch.hpp>

#include <atomic>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

TEST_CASE("call_once runs the initialisation once among many threads", "[lazy_once]") {
    for (int round = 0; round < 200; ++round) {
        std::once_flag flag;
        std::atomic<int> runs{0}, seen{0};
        std::atomic<bool> go{false};
        std::vector<std::thread> threads;
        for (int t = 0; t < 8; ++t)
            threads.emplace_back([&] {
                while (!go.load()) std::this_thread::yield();
                std::call_once(flag, [&] {
                    std::this_thread::yield();  // let the others arrive and wait
                    runs.fetch_add(1);
                });
                // Every thread returns after the initialisation has finished.
                seen.fetch_add(runs.load() == 1 ? 1 : 0);
            });
        go.store(true);
        for (auto& th : threads) th.join();
        REQUIRE(runs.load() == 1);
        REQUIRE(seen.load() == 8);
    }
}

TEST_CASE("call_once whose initialisation throws runs it again on the next call", "[lazy_once]") {
    std::once_flag flag;
    int runs = 0;
    REQUIRE_THROWS_AS(std::call_once(flag,
                                     [&] {
                                         ++runs;
                                         throw std::runtime_error("first");
                                     }),
                      std::runtime_error);
    std::call_once(flag, [&] { ++runs; });
    std::call_once(flag, [&] { ++runs; });
    REQUIRE(runs == 2);
}
