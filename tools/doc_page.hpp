#pragma once
// The command line of the generated pages' tools (aa-params-doc,
// aa-reasons-doc): the page on stdout, into a file (-o), or compared with a
// file (--check, exit 1 if it differs: ctest's *.doc_current).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace aa::tools {

// tool: the program's name; what: the page's source, for the messages
// ("the table's page"); page: builds the text.
template <typename Page>
int doc_page_main(int argc, char** argv, const char* tool, const char* description, const char* what, Page page) {
  CLI::App app{description};
  std::string output;
  std::string check;
  app.add_option("-o,--output", output, "write the page to this file");
  app.add_option("--check", check, "compare with this file; exit 1 if it differs")->excludes("--output");
  CLI11_PARSE(app, argc, argv);
  const std::string text = page();
  if (!check.empty()) {
    std::ifstream in(check, std::ios::binary);
    std::ostringstream have;
    have << in.rdbuf();
    if (in && have.str() == text) return 0;
    std::fprintf(stderr, "%s: %s is not %s: run build/bin/%s -o %s\n", tool, check.c_str(), what, tool, check.c_str());
    return 1;
  }
  if (output.empty()) {
    std::cout << text;
    return 0;
  }
  std::ofstream out(output, std::ios::binary);
  out << text;
  if (!out) {
    std::fprintf(stderr, "%s: cannot write %s\n", tool, output.c_str());
    return 1;
  }
  return 0;
}

}  // namespace aa::tools
