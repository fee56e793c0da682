// A stand-alone copy of the elastic bond passes (no damping, no plasticity) on a hexagonal
// block of 200 x 200 sites, re = 2.9 l0, 40 evaluations; prints particle evaluations per
// second and a checksum. It measured the layouts docs/performance.md compares:
//   mode 0: bonds as structures, scalar (the passes before vectorisation)
//   mode 1: structure of arrays, `#pragma omp simd` (gathers), 1/|r| computed in both passes
//   mode 2: as 1, 1/|r| kept from pass 1 for pass 2
//   mode 3: AVX2 intrinsics, far-end records packed 4 doubles and transposed, 1/|r| kept
// Build and run (bench/experiments/README.md):
//   g++ -O3 -fopenmp -fno-math-errno -mavx2 -mfma bond_passes_standalone.cpp -o bp
//   for m in 0 1 2 3; do OMP_NUM_THREADS=2 ./bp $m; done
#include <cmath>
#include <vector>
#include <cstdint>
#include <chrono>
#include <cstdio>
#include <omp.h>
#include <immintrin.h>
struct Bond { double r0x, r0y, a, b; int32_t j, broken; };
struct P { double x, y; };
int main(int argc, char** argv) {
  int side = 200; double re = 2.9;
  std::vector<P> x0;
  double dy = std::sqrt(3.0)/2;
  for (int r=0;r<side;++r) for (int c=0;c<side;++c) x0.push_back({c + 0.5*(r%2), r*dy});
  int n = x0.size();
  std::vector<int64_t> off(n+1,0); std::vector<Bond> bonds;
  // brute neighbour via grid
  for (int i=0;i<n;++i){ int r=i/side,c=i%side; for(int rr=std::max(0,r-4);rr<=std::min(side-1,r+4);++rr) for(int cc=std::max(0,c-4);cc<=std::min(side-1,c+4);++cc){int j=rr*side+cc; if(j==i)continue; double dx=x0[j].x-x0[i].x, dyy=x0[j].y-x0[i].y; double r0=std::sqrt(dx*dx+dyy*dyy); if(r0<re){double w=re/r0-1; bonds.push_back({dx,dyy,w/r0,w/(r0*r0),j,0});}} off[i+1]=bonds.size();}
  std::vector<P> x(n); std::vector<double> th(n), hc(n), hs(n), p(n), fx(n), fy(n), tq(n), theta(n);
  for(int i=0;i<n;++i){x[i]={x0[i].x+1e-3*std::sin(0.1*x0[i].y), x0[i].y+1e-3*std::cos(0.07*x0[i].x)}; theta[i]=1e-4*std::sin(0.3*i);}
  // SoA
  size_t nb=bonds.size(); std::vector<double> R0X(nb),R0Y(nb),A(nb),B(nb); std::vector<int32_t> J(nb);
  for(size_t q=0;q<nb;++q){R0X[q]=bonds[q].r0x;R0Y[q]=bonds[q].r0y;A[q]=bonds[q].a;B[q]=bonds[q].b;J[q]=bonds[q].j;}
  std::vector<double> INVV(nb); std::vector<double> REC(4*n+8); std::vector<double> X(n),Y(n); for(int i=0;i<n;++i){X[i]=x[i].x;Y[i]=x[i].y;}
  int mode = argc>1? atoi(argv[1]):0;
  int iters=40; double lam=1, dn=0.1;
  auto t0=std::chrono::steady_clock::now();
  for(int it=0;it<iters;++it){
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){hc[i]=std::cos(0.5*theta[i]); hs[i]=std::sin(0.5*theta[i]);}
    if(mode==0){
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double t=0; for(int64_t q=off[i];q<off[i+1];++q){const Bond&b=bonds[q]; int j=b.j; double rx=x[j].x-x[i].x, ry=x[j].y-x[i].y; double c=hc[i]*hc[j]-hs[i]*hs[j], s=hs[i]*hc[j]+hc[i]*hs[j]; double rr0x=c*b.r0x-s*b.r0y, rr0y=s*b.r0x+c*b.r0y; double ux=rx-rr0x, uy=ry-rr0y; double inv=1.0/std::sqrt(rx*rx+ry*ry); t+=b.a*(ux*rx+uy*ry)*inv;} th[i]=dn*t; p[i]=dn*lam*dn*t;}
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double f1=0,f2=0,t3=0; double pi=p[i]; for(int64_t q=off[i];q<off[i+1];++q){const Bond&b=bonds[q]; int j=b.j; double rx=x[j].x-x[i].x, ry=x[j].y-x[i].y; double c=hc[i]*hc[j]-hs[i]*hs[j], s=hs[i]*hc[j]+hc[i]*hs[j]; double rr0x=c*b.r0x-s*b.r0y, rr0y=s*b.r0x+c*b.r0y; double ux=rx-rr0x, uy=ry-rr0y; double inv=1.0/std::sqrt(rx*rx+ry*ry); double ex=rx*inv, ey=ry*inv; double ue=ux*ex+uy*ey; double gx=ex+(ux-ex*ue)*inv, gy=ey+(uy-ey*ue)*inv; double cru=rx*uy-ry*ux, exu=cru*inv; double fv=b.a*(pi+p[j]); double bb=b.b; double cg=fv+bb*ue; f1+=cg*gx+bb*ux; f2+=cg*gy+bb*uy; t3+=cg*exu+bb*cru;} fx[i]=f1;fy[i]=f2;tq[i]=t3;}
    } else if (mode==3) {
      double* __restrict RC=REC.data();
      const double* __restrict ra=R0X.data(); const double* __restrict rb=R0Y.data(); const double* __restrict AA=A.data(); const double* __restrict BB=B.data(); const int32_t* __restrict JJ=J.data(); const double* __restrict PP=p.data(); double* __restrict IV=INVV.data();
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){RC[4*i]=X[i];RC[4*i+1]=Y[i];RC[4*i+2]=hc[i];RC[4*i+3]=hs[i];}
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ const __m256d xi=_mm256_set1_pd(RC[4*i]), yi=_mm256_set1_pd(RC[4*i+1]), ci=_mm256_set1_pd(RC[4*i+2]), si=_mm256_set1_pd(RC[4*i+3]);
      __m256d tv=_mm256_setzero_pd(); int64_t q=off[i]; const int64_t e=off[i+1];
      for(;q+4<=e;q+=4){
        __m256d r0=_mm256_loadu_pd(RC+4*JJ[q]), r1=_mm256_loadu_pd(RC+4*JJ[q+1]), r2=_mm256_loadu_pd(RC+4*JJ[q+2]), r3=_mm256_loadu_pd(RC+4*JJ[q+3]);
        __m256d t0=_mm256_unpacklo_pd(r0,r1), t1=_mm256_unpackhi_pd(r0,r1), t2=_mm256_unpacklo_pd(r2,r3), t3=_mm256_unpackhi_pd(r2,r3);
        __m256d xj=_mm256_permute2f128_pd(t0,t2,0x20), yj=_mm256_permute2f128_pd(t1,t3,0x20), cj=_mm256_permute2f128_pd(t0,t2,0x31), sj=_mm256_permute2f128_pd(t1,t3,0x31);
        __m256d rx=_mm256_sub_pd(xj,xi), ry=_mm256_sub_pd(yj,yi);
        __m256d c=_mm256_fmsub_pd(ci,cj,_mm256_mul_pd(si,sj)), s=_mm256_fmadd_pd(si,cj,_mm256_mul_pd(ci,sj));
        __m256d R0X4=_mm256_loadu_pd(ra+q), R0Y4=_mm256_loadu_pd(rb+q);
        __m256d ux=_mm256_sub_pd(rx,_mm256_fmsub_pd(c,R0X4,_mm256_mul_pd(s,R0Y4))), uy=_mm256_sub_pd(ry,_mm256_fmadd_pd(s,R0X4,_mm256_mul_pd(c,R0Y4)));
        __m256d inv=_mm256_div_pd(_mm256_set1_pd(1.0),_mm256_sqrt_pd(_mm256_fmadd_pd(rx,rx,_mm256_mul_pd(ry,ry))));
        _mm256_storeu_pd(IV+q,inv);
        tv=_mm256_fmadd_pd(_mm256_mul_pd(_mm256_loadu_pd(AA+q),inv),_mm256_fmadd_pd(ux,rx,_mm256_mul_pd(uy,ry)),tv);
      }
      double tt[4]; _mm256_storeu_pd(tt,tv); double t=(tt[0]+tt[1])+(tt[2]+tt[3]);
      for(;q<e;++q){int j=JJ[q]; double rx=RC[4*j]-RC[4*i], ry=RC[4*j+1]-RC[4*i+1]; double c=RC[4*i+2]*RC[4*j+2]-RC[4*i+3]*RC[4*j+3], s=RC[4*i+3]*RC[4*j+2]+RC[4*i+2]*RC[4*j+3]; double ux=rx-(c*ra[q]-s*rb[q]), uy=ry-(s*ra[q]+c*rb[q]); double inv=1.0/std::sqrt(rx*rx+ry*ry); IV[q]=inv; t+=AA[q]*(ux*rx+uy*ry)*inv;}
      th[i]=dn*t; p[i]=dn*lam*dn*t;}
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ const __m256d xi=_mm256_set1_pd(RC[4*i]), yi=_mm256_set1_pd(RC[4*i+1]), ci=_mm256_set1_pd(RC[4*i+2]), si=_mm256_set1_pd(RC[4*i+3]); const __m256d pi=_mm256_set1_pd(PP[i]);
      __m256d F1=_mm256_setzero_pd(),F2=F1,T3=F1; int64_t q=off[i]; const int64_t e=off[i+1];
      for(;q+4<=e;q+=4){
        const int j0=JJ[q],j1=JJ[q+1],j2=JJ[q+2],j3=JJ[q+3];
        __m256d r0=_mm256_loadu_pd(RC+4*j0), r1=_mm256_loadu_pd(RC+4*j1), r2=_mm256_loadu_pd(RC+4*j2), r3=_mm256_loadu_pd(RC+4*j3);
        __m256d t0=_mm256_unpacklo_pd(r0,r1), t1=_mm256_unpackhi_pd(r0,r1), t2=_mm256_unpacklo_pd(r2,r3), t3=_mm256_unpackhi_pd(r2,r3);
        __m256d xj=_mm256_permute2f128_pd(t0,t2,0x20), yj=_mm256_permute2f128_pd(t1,t3,0x20), cj=_mm256_permute2f128_pd(t0,t2,0x31), sj=_mm256_permute2f128_pd(t1,t3,0x31);
        __m256d rx=_mm256_sub_pd(xj,xi), ry=_mm256_sub_pd(yj,yi);
        __m256d c=_mm256_fmsub_pd(ci,cj,_mm256_mul_pd(si,sj)), s=_mm256_fmadd_pd(si,cj,_mm256_mul_pd(ci,sj));
        __m256d R0X4=_mm256_loadu_pd(ra+q), R0Y4=_mm256_loadu_pd(rb+q);
        __m256d ux=_mm256_sub_pd(rx,_mm256_fmsub_pd(c,R0X4,_mm256_mul_pd(s,R0Y4))), uy=_mm256_sub_pd(ry,_mm256_fmadd_pd(s,R0X4,_mm256_mul_pd(c,R0Y4)));
        __m256d inv=_mm256_loadu_pd(IV+q);
        __m256d ex=_mm256_mul_pd(rx,inv), ey=_mm256_mul_pd(ry,inv);
        __m256d ue=_mm256_fmadd_pd(ux,ex,_mm256_mul_pd(uy,ey));
        __m256d gx=_mm256_fmadd_pd(_mm256_fnmadd_pd(ex,ue,ux),inv,ex), gy=_mm256_fmadd_pd(_mm256_fnmadd_pd(ey,ue,uy),inv,ey);
        __m256d cru=_mm256_fmsub_pd(rx,uy,_mm256_mul_pd(ry,ux)), exu=_mm256_mul_pd(cru,inv);
        __m256d pj=_mm256_set_pd(PP[j3],PP[j2],PP[j1],PP[j0]);
        __m256d fv=_mm256_mul_pd(_mm256_loadu_pd(AA+q),_mm256_add_pd(pi,pj)); __m256d bb=_mm256_loadu_pd(BB+q);
        __m256d cg=_mm256_fmadd_pd(bb,ue,fv);
        F1=_mm256_add_pd(F1,_mm256_fmadd_pd(cg,gx,_mm256_mul_pd(bb,ux)));
        F2=_mm256_add_pd(F2,_mm256_fmadd_pd(cg,gy,_mm256_mul_pd(bb,uy)));
        T3=_mm256_add_pd(T3,_mm256_fmadd_pd(cg,exu,_mm256_mul_pd(bb,cru)));
      }
      double a1[4],a2[4],a3[4]; _mm256_storeu_pd(a1,F1);_mm256_storeu_pd(a2,F2);_mm256_storeu_pd(a3,T3);
      double f1=(a1[0]+a1[1])+(a1[2]+a1[3]), f2=(a2[0]+a2[1])+(a2[2]+a2[3]), t3=(a3[0]+a3[1])+(a3[2]+a3[3]); const double pis=PP[i];
      for(;q<e;++q){int j=JJ[q]; double rx=RC[4*j]-RC[4*i], ry=RC[4*j+1]-RC[4*i+1]; double c=RC[4*i+2]*RC[4*j+2]-RC[4*i+3]*RC[4*j+3], s=RC[4*i+3]*RC[4*j+2]+RC[4*i+2]*RC[4*j+3]; double ux=rx-(c*ra[q]-s*rb[q]), uy=ry-(s*ra[q]+c*rb[q]); double inv=IV[q]; double ex=rx*inv, ey=ry*inv; double ue=ux*ex+uy*ey; double gx=ex+(ux-ex*ue)*inv, gy=ey+(uy-ey*ue)*inv; double cru=rx*uy-ry*ux, exu=cru*inv; double fv=AA[q]*(pis+PP[j]); double bb=BB[q]; double cg=fv+bb*ue; f1+=cg*gx+bb*ux; f2+=cg*gy+bb*uy; t3+=cg*exu+bb*cru;}
      fx[i]=f1;fy[i]=f2;tq[i]=t3;}
    } else if (mode==2) {
      const double* __restrict XX=X.data(); const double* __restrict YY=Y.data(); const double* __restrict HC=hc.data(); const double* __restrict HS=hs.data();
      const double* __restrict ra=R0X.data(); const double* __restrict rb=R0Y.data(); const double* __restrict AA=A.data(); const double* __restrict BB=B.data(); const int32_t* __restrict JJ=J.data(); const double* __restrict PP=p.data(); double* __restrict IV=INVV.data();
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double t=0; const double xi=XX[i], yi=YY[i], ci=HC[i], si=HS[i];
#pragma omp simd reduction(+:t)
      for(int64_t q=off[i];q<off[i+1];++q){ int j=JJ[q]; double rx=XX[j]-xi, ry=YY[j]-yi; double c=ci*HC[j]-si*HS[j], s=si*HC[j]+ci*HS[j]; double rr0x=c*ra[q]-s*rb[q], rr0y=s*ra[q]+c*rb[q]; double ux=rx-rr0x, uy=ry-rr0y; double inv=1.0/std::sqrt(rx*rx+ry*ry); IV[q]=inv; t+=AA[q]*(ux*rx+uy*ry)*inv;} th[i]=dn*t; p[i]=dn*lam*dn*t;}
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double f1=0,f2=0,t3=0; const double pi=PP[i]; const double xi=XX[i], yi=YY[i], ci=HC[i], si=HS[i];
#pragma omp simd reduction(+:f1,f2,t3)
      for(int64_t q=off[i];q<off[i+1];++q){ int j=JJ[q]; double rx=XX[j]-xi, ry=YY[j]-yi; double c=ci*HC[j]-si*HS[j], s=si*HC[j]+ci*HS[j]; double rr0x=c*ra[q]-s*rb[q], rr0y=s*ra[q]+c*rb[q]; double ux=rx-rr0x, uy=ry-rr0y; double inv=IV[q]; double ex=rx*inv, ey=ry*inv; double ue=ux*ex+uy*ey; double gx=ex+(ux-ex*ue)*inv, gy=ey+(uy-ey*ue)*inv; double cru=rx*uy-ry*ux, exu=cru*inv; double fv=AA[q]*(pi+PP[j]); double bb=BB[q]; double cg=fv+bb*ue; f1+=cg*gx+bb*ux; f2+=cg*gy+bb*uy; t3+=cg*exu+bb*cru;} fx[i]=f1;fy[i]=f2;tq[i]=t3;}
    } else {
      const double* __restrict XX=X.data(); const double* __restrict YY=Y.data(); const double* __restrict HC=hc.data(); const double* __restrict HS=hs.data();
      const double* __restrict ra=R0X.data(); const double* __restrict rb=R0Y.data(); const double* __restrict AA=A.data(); const double* __restrict BB=B.data(); const int32_t* __restrict JJ=J.data(); const double* __restrict PP=p.data();
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double t=0; const double xi=XX[i], yi=YY[i], ci=HC[i], si=HS[i];
#pragma omp simd reduction(+:t)
      for(int64_t q=off[i];q<off[i+1];++q){ int j=JJ[q]; double rx=XX[j]-xi, ry=YY[j]-yi; double c=ci*HC[j]-si*HS[j], s=si*HC[j]+ci*HS[j]; double rr0x=c*ra[q]-s*rb[q], rr0y=s*ra[q]+c*rb[q]; double ux=rx-rr0x, uy=ry-rr0y; double inv=1.0/std::sqrt(rx*rx+ry*ry); t+=AA[q]*(ux*rx+uy*ry)*inv;} th[i]=dn*t; p[i]=dn*lam*dn*t;}
#pragma omp for schedule(static)
    for(int i=0;i<n;++i){ double f1=0,f2=0,t3=0; const double pi=PP[i]; const double xi=XX[i], yi=YY[i], ci=HC[i], si=HS[i];
#pragma omp simd reduction(+:f1,f2,t3)
      for(int64_t q=off[i];q<off[i+1];++q){ int j=JJ[q]; double rx=XX[j]-xi, ry=YY[j]-yi; double c=ci*HC[j]-si*HS[j], s=si*HC[j]+ci*HS[j]; double rr0x=c*ra[q]-s*rb[q], rr0y=s*ra[q]+c*rb[q]; double ux=rx-rr0x, uy=ry-rr0y; double inv=1.0/std::sqrt(rx*rx+ry*ry); double ex=rx*inv, ey=ry*inv; double ue=ux*ex+uy*ey; double gx=ex+(ux-ex*ue)*inv, gy=ey+(uy-ey*ue)*inv; double cru=rx*uy-ry*ux, exu=cru*inv; double fv=AA[q]*(pi+PP[j]); double bb=BB[q]; double cg=fv+bb*ue; f1+=cg*gx+bb*ux; f2+=cg*gy+bb*uy; t3+=cg*exu+bb*cru;} fx[i]=f1;fy[i]=f2;tq[i]=t3;}
    }
  }}
  double dt=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
  double s=0; for(int i=0;i<n;++i) s+=fx[i]+tq[i];
  printf("mode %d threads %d: %.3g particle-evals/s  (bonds/p %.1f) chk %.17g\n", mode, omp_get_max_threads(), n*(double)iters/dt, nb/(double)n, s);
}
