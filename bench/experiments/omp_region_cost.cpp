// The cost of one OpenMP parallel region with three worksharing loops (three barriers),
// the shape of MpsElasticOperator::compute, with no work in it:
//   g++ -O2 -fopenmp omp_region_cost.cpp -o orc && OMP_NUM_THREADS=2 ./orc
#include <omp.h>
#include <chrono>
#include <cstdio>
int main(){ volatile double x=0; int N=20000;
 auto t0=std::chrono::steady_clock::now();
 for(int k=0;k<N;++k){
#pragma omp parallel
 { 
#pragma omp for
  for(int i=0;i<2;++i) x+=1;
#pragma omp for
  for(int i=0;i<2;++i) x+=1;
#pragma omp for
  for(int i=0;i<2;++i) x+=1;
 }}
 double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
 printf("%.2f us per region with 3 barriers\n", dt/N*1e6);
}
