#include "cli.h"

int main(int argc, char** argv) { return sonar_nn::cli::run(argc, argv); }
