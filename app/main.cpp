#include <cstdio>
int main() { std::puts("trajopt " TRAJOPT_VERSION); return 0; }
