#include <cstdio>
#include "hexframe/api.h"
int main() { std::printf("hexframe %s\n", hexframe::version()); return 0; }
