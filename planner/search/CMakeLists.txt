# Multi-start global search of one grid point, and its JSON form.
spingrasp_library(search SOURCES global_search.cc search_json.cc initial_guess.cc DEPS spingrasp::validation nlohmann_json::nlohmann_json)
