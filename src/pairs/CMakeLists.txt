jamflow_add_module(NAME pairs SOURCES interaction_model.cpp contact_book.cpp pair_state.cpp kinds.cpp
                   DEPS jamflow::interactions jamflow::neighbour jamflow::parallel)
