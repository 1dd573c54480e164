#include <cstdio>
int main() { std::puts("fragfit: not built yet"); return 1; }
