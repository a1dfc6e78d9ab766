# store: the component blob codec and the SQLite database hand.db (issue 3).
add_library(hp_store STATIC blob.c store.c store_pool.c)
set_target_properties(hp_store PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS ON)
target_include_directories(hp_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(hp_store PUBLIC hp_model hp_render PkgConfig::SQLITE Threads::Threads)
