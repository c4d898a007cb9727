#pragma once
// The OpenSubdiv regression shapes (tests/data/opensubdiv, or $LISSE_CORPUS) for the C++ tests.
#include <dirent.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

namespace lisse::test {

inline std::string corpusDir() {
  const char* env = std::getenv("LISSE_CORPUS");
  return env && *env ? env : LISSE_CORPUS_DIR;
}

// Every .obj of the corpus, full paths, sorted.
inline std::vector<std::string> corpusFiles() {
  std::vector<std::string> files;
  if (DIR* d = opendir(corpusDir().c_str())) {
    while (dirent* e = readdir(d)) {
      std::string n = e->d_name;
      if (n.size() > 4 && n.substr(n.size() - 4) == ".obj") files.push_back(corpusDir() + "/" + n);
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace lisse::test
