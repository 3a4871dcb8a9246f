#The independent verifier of allocations, the exhaustive search(brute force) and the explainer
#of "no allocation" answers.Shares no code with delegation / : it reads only the TST model, the
#platform models and the cost model.See docs / delegation.md, "Verification".
add_library(tstsim_verify STATIC network.cpp verifier.cpp brute_force.cpp explain.cpp cover.cpp
                                 lower_bound.cpp)
    add_library(tstsim::verify ALIAS tstsim_verify)
        target_include_directories(tstsim_verify PUBLIC ${PROJECT_SOURCE_DIR})
            target_link_libraries(tstsim_verify PUBLIC tstsim::common tstsim::tst tstsim::vehicles_cost
                                      nlohmann_json::nlohmann_json PRIVATE tstsim_warnings)
